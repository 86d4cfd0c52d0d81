# A minimal valid experiment for the kernel tests: one encoder section.
encoder: test_good
seed: 7
extra:
  list: [1, 2, 3]
  nested: {a: 1, b: two}
