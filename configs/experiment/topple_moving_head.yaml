# Experiment 1 in the paper's harder condition: the head (and so the view) moves with the arm pose, as on
# the iCub. docs/stand-in-world.md measured that this hides the cup from linear slow features of raw pixels (the
# slowest feature becomes the hand's x position), so the encoder here is a chain: per-eye gray-level
# histograms (which do not move with the view), IncSFA with three slow features, and the one of them with
# the lowest excess kurtosis (configs/encoder/histogram_incsfa3_kurtosis.yaml; measured per seed in
# plugins/kurtosis_select/README.md). `encoder=incsfa` runs the raw-pixel encoder.
# One exploratory option, a random walk over the 10 x 5 pose grid; the cup stands near cell (2, 2) (the
# simulator's cup home). Curious Dr. MISFA trains one encoder-chain + ROC module on the stream until its
# estimation error falls below delta, freezes it, and builds the topple skill on it.
#
#   skillab run configs/experiment/topple_moving_head.yaml         # the Bullet humanoid (default)
#   skillab run configs/experiment/topple_moving_head.yaml simulator=grid renderer=sketch roadmap=grid_trm
#
# The report is <out>/report.html. See core/src/pipeline/README.md for what each setting does and why
# the defaults are what they are.
defaults:
  simulator: bullet      # Bullet humanoid at a table with a cup and an interactor
  renderer: osmesa       # two 100 x 75 gray eye images, I = 15000
  roadmap: nes_trm       # xNES task-relevant roadmap, cached
  encoder: histogram_incsfa3_kurtosis  # chain: histogram (32 bins per eye) -> IncSFA (J = 3) ->
                                       # the lowest-kurtosis output
  clusterer: roc         # N_max = 3, beta = 0.01
  learner: lspi          # model-based LSPI (internal policy and skill policy)
  curiosity: default     # the code's defaults (configs/curiosity/default.yaml ...), departures below
  skills: default
  evaluation: default
  output: default
seed: 0
name: topple_moving_head
simulator:
  eyes:
    gaze: follow_pose    # the head moves with the arm's pose (Bullet: the roadmap's torso and head joints)

options:
  - name: random_walk
    kind: random_walk    # the six actions uniformly
    timeout: 20          # tau: steps per execution = the curiosity reward's window

curiosity:
  max_samples: 40000     # give up after this many curiosity samples
  target_modules: 1      # stop once one new module is frozen

abstractions:
  load: null             # a run directory, abstraction or skill to start with (see grasp.yaml)
