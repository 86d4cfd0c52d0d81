base: ../experiment/topple.yaml
seeds: range(0, 1e30)
