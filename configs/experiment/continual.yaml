# Beyond the paper, after CCSA (Kompella et al. 2017): three skills in one continual run, each made
# from the streams of the options the skill before it made. From nothing:
#   1. toppling, learned on the random walk;
#   2. grasping, learned on explore_cup, the "biased-init & explore" option made from skill 1 (it
#      explores the 3 x 3 cells around where the topple skill found its reward);
#   3. placing the cup on the tray, learned on carry_cup, the "chunk & explore" option made from
#      skill 2: it runs the grasp skill until it terminates, then random-walks with what the hand
#      holds; a Hand-open over the tray sets the cup there, and the interactor brings it home after
#      the tray's delay (tray.delay, 100-300 steps by default: longer than the grasp world's).
#
#   skillab run configs/experiment/continual.yaml                       # the Bullet humanoid
#   skillab run configs/experiment/continual.yaml simulator=grid renderer=sketch roadmap=grid_trm
#
# Curiosity and skills are the code's defaults; the world is the grasp world with a tray.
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
  world: grasp           # the grasp world (configs/world/grasp.yaml)
seed: 0
name: continual
simulator:
  tray:
    cell: [4, 2]         # two cells east of the cup's home, clear of it (the grasp world's rules come from world: grasp)

options:
  - name: random_walk
    kind: random_walk
    timeout: 20
  - name: explore_cup
    kind: skill_biased_explore # made from skill 1 (toppling): explore around its reward cell
    skill: 1
    radius: 1
    timeout: 20
    hand_rule: carry     # as in grasp.yaml: a grasped cup is carried around and put back at the centre
  - name: carry_cup
    kind: skill_chunk_explore  # made from skill 2 (grasping): the grasp skill's policy until it
    skill: 2             # terminates, then a random walk with whatever the hand holds
    timeout: 20

curiosity:
  max_samples: 200000
  target_modules: 3      # toppling, grasping, placing

abstractions:
  load: null
