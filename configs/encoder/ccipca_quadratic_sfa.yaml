# Encoder chain: quadratic slow feature analysis in the learner's form. `ccipca` whitens the frames
# online to their 10 leading principal directions (one update per sample); `quadratic` expands them to
# the 10 values and their 55 pairwise products; `batch_sfa` accumulates the moments of those 65 values
# and of their time differences every sample and solves SFA exactly on all data seen every 500 samples
# (at 65 dimensions the moments cost about 2 µs a sample). Measured (docs/findings.md, "An encoder
# that tells held from lying"): a supervised readout of the 65 values tells a held cup from a lying one
# with AUC 0.74-0.92 depending on the seed, the batch topple agreement stays within 0.02 of incsfa's,
# but in Experiment 1 (Bullet seeds 0-2) the module froze on another feature, at 0.727, or not at all:
# not a default. Override a stage's parameter with encoder.batch_sfa.refit_every=1000.
plugin: chain
stages: [ccipca, quadratic, batch_sfa]
ccipca:
  output_dim: 10            # whitened principal directions (incsfa's max_whitening_dim)
quadratic:
  linear: true              # 10 + 55 = 65 values
batch_sfa:
  output_dim: 1
  window: 0                 # all data seen: the moments are sums over every sample
  refit_every: 500
  max_whitening_dim: 65     # the whole expanded space ...
  variance_share: 0.999     # ... but its last 0.1 % of variance
