# Beyond the paper: everything from nothing in one run. Four exploratory options -- the random walk,
# "biased-init & explore" made from the first skill learned, and two unlearnable streams: seeded noise
# (the robot "watching static") and the robot's own frames in random order --
# and no abstraction to start with. Curiosity should learn the easier abstraction (toppling) first, then
# the harder one (grasping), and learn to ignore the noise, which is unlearnable.
defaults:
  simulator: bullet
  renderer: osmesa
  roadmap: nes_trm
  encoder: incsfa
  clusterer: roc
  learner: lspi
seed: 0
name: curious

options:
  - name: random_walk
    kind: random_walk
    timeout: 20
  - name: explore_cup
    kind: skill_biased_explore # made from the first skill (the topple skill, once it exists): explore
    skill: 1             # within one cell of where that skill found its reward; nobody tells the robot
    radius: 1            # where the cup is
    timeout: 20
  - name: static
    kind: noise          # uniform noise observations; the robot does not move
    timeout: 20
  - name: replay
    kind: shuffled_frames # the robot's own frames (2,000 of a seeded random walk in a world of its own)
    frames: 2000         # played in random order: the world's pixels without their temporal structure,
    timeout: 20          # unlearnable like the noise but not told apart from the world by its mean

curiosity:
  delta: 0.3
  gate_delta: 0.6
  eta: 0.2
  reward: stream         # progress on the chosen option's own stream (pipeline README): with `total` the
                         # agent cycled through the three streams and nothing froze (0 of 4 grid seeds);
                         # with `stream` all 4 grid and both bullet seeds froze cup_toppled first; `progress`
                         # (absolute learning progress) cycled in even thirds on 5 grid seeds
  epsilon: 1.0
  epsilon_decay: 0.995
  gamma: 0.9
  error_smoothing: 0.01
  min_samples: 2000
  structure_window: 1000
  min_share: 0.03
  min_separation: 1.0
  min_contrast: 5.0
  min_option_share: 0.8
  max_flip_rate: 0.05
  restart_samples: 10000 # a module that trained this long without freezing is replaced (the noise can spoil it)
  max_samples: 120000
  target_modules: 2      # toppling and grasping
  extra_iterations: 200  # keep running after the second freeze, to see where curiosity goes
  start: null

skills:
  build: true
  quantizer: threshold
  hysteresis: 0.5
  reward: change
  terminal: true
  persistence: 10
  logged_samples: 500
  extra_samples: 5000
  gamma: 0.9
  timeout: 30

evaluation:
  enabled: true
  samples: 4000
  episodes: 100
  horizon: 0
  min_minority: 0.005

abstractions:
  load: null

output:
  samples_csv: true
  figures: true
