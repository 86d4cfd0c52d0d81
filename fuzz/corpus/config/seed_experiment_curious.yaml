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
  curiosity: default
  skills: default
  evaluation: default
  output: default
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

# Where this experiment departs from the code's defaults (configs/curiosity/default.yaml); one set for
# every experiment was measured not to work yet (core/src/pipeline/README.md, "Known problems").
curiosity:
  reward: stream         # progress on the chosen option's own stream (pipeline README): with `total` the
                         # agent cycled through the three streams and nothing froze (0 of 4 grid seeds);
                         # with `stream` all 4 grid and both bullet seeds froze cup_toppled first; `progress`
                         # (absolute learning progress) cycled in even thirds on 5 grid seeds
  min_samples: 2000
  min_share: 0.03
  max_samples: 120000
  target_modules: 2      # toppling and grasping
  extra_iterations: 200  # keep running after the second freeze, to see where curiosity goes

abstractions:
  load: null
