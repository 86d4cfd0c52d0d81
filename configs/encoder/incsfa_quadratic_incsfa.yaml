# Encoder chain: quadratic slow feature analysis online (SFA-2 in the learner's form). IncSFA whitens
# the frames to at most 10 principal directions and passes all 10 of its slow features (a rotation of
# the whitened space); `quadratic` expands them to their 55 pairwise products besides the 10 inputs;
# a second IncSFA finds the slowest direction of those 65 values. Batch, this space separates a held
# cup from a lying one (docs/findings.md, "An encoder that tells held from lying"). Override a stage's
# parameter with encoder.sfa2.mca_rate=0.02.
plugin: chain
stages: [incsfa, quadratic, sfa2]
incsfa:
  max_whitening_dim: 10
  output_dim: 10            # every whitened direction goes on
quadratic:
  linear: true              # 10 + 55 = 65 values
sfa2:
  plugin: incsfa
  max_whitening_dim: 65     # whiten the whole expanded space
  variance_share: 1.0
  output_dim: 1
