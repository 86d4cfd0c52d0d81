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
  world: grasp           # the grasp world (configs/world/grasp.yaml), where a grasp can happen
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
    hand_rule: carry     # as in grasp.yaml: a grasped cup is carried around and put back at the centre
  - name: static
    kind: noise          # uniform noise observations; the robot does not move
    timeout: 20
  - name: replay
    kind: shuffled_frames # the robot's own frames (2,000 of a seeded random walk in a world of its own)
    frames: 2000         # played in random order: the world's pixels without their temporal structure,
    timeout: 20          # unlearnable like the noise but not told apart from the world by its mean

curiosity:
  max_samples: 120000
  target_modules: 2      # toppling and grasping

abstractions:
  load: null
