base: ../experiment/topple.yaml
grid:
  a: range(0, 100000)
  b: range(0, 100000)
  c: range(0, 100000)
  d: range(0, 100000)
