# Experiment 1 (paper, sec. IV-A): the robot learns to topple a cup.
# One exploratory option, a random walk over the 10 x 5 pose grid; the cup stands near cell (2, 2) (the
# simulator's cup home). Curious Dr. MISFA trains one IncSFA + ROC module on the stream until its
# estimation error falls below delta, freezes it, and builds the topple skill on it.
#
#   skillab run configs/experiment/topple.yaml                       # the Bullet humanoid (default)
#   skillab run configs/experiment/topple.yaml simulator=grid renderer=sketch roadmap=grid_trm
#
# Everything else is the code's defaults: curiosity, skills and evaluation as `skillab config` prints
# them, each with its reason in core/src/pipeline/README.md ("Defaults and why"); the view and
# the world's rules are the simulator's group file (configs/simulator/bullet.yaml). The robot starts
# with its hand open; skills plan on the cell and the hand command, so the topple skill learns to
# close, then push. The report is <out>/report.html.
defaults:
  simulator: bullet      # Bullet humanoid at a table with a cup and an interactor; gaze fixed on the table
  renderer: osmesa       # two 100 x 75 gray eye images, I = 15000
  roadmap: nes_trm       # xNES task-relevant roadmap, cached
  encoder: incsfa        # CCIPCA (at most 10 whitening dims) + MCA, J = 1
  clusterer: roc         # N_max = 3, beta = 0.01
  learner: lspi          # model-based LSPI (internal policy and skill policy)
  curiosity: default     # configs/curiosity/default.yaml: the code's defaults, every key
  skills: default
  evaluation: default
  output: default
seed: 0
name: topple

options:
  - name: random_walk
    kind: random_walk    # the six actions uniformly
    timeout: 20          # tau: steps per execution = the curiosity reward's window

curiosity:
  max_samples: 40000     # give up after this many curiosity samples
  target_modules: 1      # stop once one new module is frozen

abstractions:
  load: null             # a run directory, abstraction or skill to start with (see grasp.yaml)
