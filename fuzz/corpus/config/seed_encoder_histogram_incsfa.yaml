# Encoder chain: per-eye gray-level histograms, then IncSFA on them. A histogram does not move when the
# view shifts (the moving-head condition, docs/stand-in-world.md); IncSFA then finds the slowest change of
# what is seen. Override a stage's parameter with encoder.incsfa.mca_rate=0.02.
plugin: chain
stages: [histogram, incsfa]
histogram:
  bins: 32                  # per eye (docs/stand-in-world.md: 32)
incsfa:
  max_whitening_dim: 10
  output_dim: 1
