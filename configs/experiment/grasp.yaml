# Experiment 2 (paper, sec. IV-B): the robot learns to grasp the cup.
# Two exploratory options: the random walk and "biased-init & explore" made from the topple skill: start
# near the cell where the topple skill found its reward and random-walk within one cell of it. The topple
# abstraction is in the abstraction set from the start: the random walk, the option it was learned on, is
# assigned to it and not explored again (curiosity.assign_options). The world is the grasp world
# (configs/world/grasp.yaml), in which a grasp can happen; curiosity and skills are the code's defaults.
#
# Start from a topple run (recommended, the paper's set-up):
#   skillab run configs/experiment/topple.yaml --out runs/topple
#   skillab run configs/experiment/grasp.yaml abstractions.load=runs/topple --out runs/grasp
# Without abstractions.load the run learns the topple abstraction first from the random walk alone (the
# biased option joins the internal state set once the topple skill exists), then the grasp.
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
  world: grasp           # the rules under which a grasp can happen (shared with curious and continual)
seed: 0
name: grasp

options:
  - name: random_walk
    kind: random_walk
    timeout: 20
  - name: explore_cup
    kind: skill_biased_explore # made from the topple skill: walk (unobserved) into the region around the
    skill: 1             # cell where skill 1 (the topple skill) found its reward, then random-walk inside
                         # it; the option joins once that skill exists. The robot is not told where the
                         # cup is.
    radius: 1            # Chebyshev radius: the 3 x 3 cells around it
    timeout: 20
    hand_rule: carry     # a hand closed away from the centre holds still (a closed hand moved into the
                         # cup's cell knocks it over); one closed in the centre carries what it holds
                         # and opens only back there, so a grasped cup is moved around and put back

curiosity:
  max_samples: 80000
  target_modules: 1      # one new module: the grasp (two when the topple module is learned here first)

abstractions:
  load: null             # e.g. runs/topple (a topple run directory)
