base: ../experiment/topple.yaml
seeds: range(-1e308, 1e308, 1)
