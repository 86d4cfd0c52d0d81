# Encoder chain: per-eye gray-level histograms, IncSFA with three slow features, then the one of them
# with the lowest running excess kurtosis (docs/stand-in-world.md's batch lead, online). Override a stage's
# parameter with encoder.incsfa.mca_rate=0.02.
plugin: chain
stages: [histogram, incsfa, kurtosis_select]
histogram:
  bins: 32                  # per eye (docs/stand-in-world.md: 32)
incsfa:
  max_whitening_dim: 10
  output_dim: 3             # three slow features to choose among
kurtosis_select:
  window: 2000              # samples of the running moments
  warmup: 500
  hysteresis: 0.3
