# Experiment 2 (paper, sec. IV-B): the robot learns to grasp the cup.
# Two exploratory options: the random walk and "biased-init & explore" made from the topple skill: start
# near the cell where the topple skill found its reward and random-walk within one cell of it. The topple
# abstraction is in the abstraction set from the start: the random walk, the option it was learned on, is
# assigned to it and not explored again (curiosity.assign_options), and gating keeps toppling in
# explore_cup's windows from being learned again. The new module encodes the grasp, not yet to 0.9 on
# every seed (bullet seeds 0 / 1: cup_grasped 0.869 / 0.910); the grasp skill succeeds in 87 / 93 % of its
# episodes against the random walk's 4 / 8 % (core/src/pipeline/README.md, "Known problems").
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
seed: 0
name: grasp
simulator:
  when:
    # The interactor may act wherever the hand is (not only east of the cup), sooner, and also brings
    # home a cup that a grasp carried off and put down elsewhere: inside explore_cup's 3 x 3 cells a
    # cup left lying or standing away from home stayed there for good (pipeline README).
    # grasp_hold: upright keeps repeated grasps at the home cell working (20 of 20 instead of 5).
    # release_home and interactor_return_radii keep the standing cup on its spot: otherwise it
    # wandered 9-15 mm between returns, a slow drift that the grasp feature encoded (batch linear SFA
    # on 16,000 frames of explore_cup: cup_grasped agreement 0.65-0.93 depending on the whitening
    # dimensions before, 0.93-0.95 for 9 to 15 dimensions after).
    bullet: {interactor_hand_cells: [0, 0, 9, 4], interactor_delay: [20, 60], interactor_returns: displaced,
             grasp_hold: upright, release_home: true, interactor_return_radii: 0.15, cup_home_jitter: 0}
    # cup_home_jitter 0: from a cup placed with the default 2 mm jitter 76-78 % of the grasps at the
    # centre held against 93-100 % once releases had set it on its exact spot; a missed grasp leaves
    # an empty closed hand that the carry rule walks around and that knocks the cup over (the
    # evaluation's fresh world had the cup toppled 13 % of the time against 2-5 % in training).
    # The same rules on the grid world: an open hand enters the cup's cell from any side, only a
    # closed one knocks the cup over; the interactor acts anywhere and brings a displaced cup home.
    grid: {cup: {safe_approach: any}, interactor: {keep_out: [], delay: [20, 60], returns: displaced}}

options:
  - name: random_walk
    kind: random_walk
    timeout: 20
  - name: explore_cup
    kind: skill_biased_explore # made from the topple skill: walk (unobserved) into the region around the
    skill: 1             # cell where skill 1 (the topple skill) found its reward, then random-walk inside
                         # it; the option joins once that skill exists. The robot is not told where the
                         # cup is: the topple skill's reward cell is the cup's home (2, 2) on all 20
                         # bullet topple runs measured (core/src/pipeline/README.md)
    radius: 1            # Chebyshev radius: the 3 x 3 cells around it
    timeout: 20
    hand_rule: carry     # a hand closed away from the centre holds still (a closed hand moved into the
                         # cup's cell knocks it over); one closed in the centre carries what it holds
                         # and opens only back there, so a grasped cup is moved around and put back

# Where this experiment departs from the code's defaults (configs/curiosity/default.yaml and
# configs/skills/default.yaml); one set for both experiments was measured not to work yet
# (core/src/pipeline/README.md, "Known problems").
curiosity:
  gate_delta: 0.1        # below δ: the topple abstraction's error on explore_cup's windows does not tell
                         # topples from grasps (bullet medians: grasp windows 0.27, topple 0.32,
                         # neither 0.40), so at δ = 0.3 it took 309 of 475 grasp windows and 18 of 39
                         # topple windows; at 0.1 about 1 % of the windows. The random walk's windows
                         # do not reach the adaptive module at all (assign_options).
  min_samples: 20000     # the grasp feature settles after ~15,000 samples (agreement over 5,000-sample
                         # blocks: 0.64-0.81 before, 0.86-0.94 after); at 2,000 a module froze at
                         # ~10,000 on a feature matching nothing
  min_share: 0.03
  restart_samples: 0     # never replace the adaptive module (it freezes at 20,000-40,000 samples)
  max_samples: 80000
  target_modules: 1      # one new module: the grasp (two when the topple module is learned here first)

skills:
  quantizer: means       # the grasped prototype sat in the cluster's tail (see the pipeline README)

abstractions:
  load: null             # e.g. runs/topple (a topple run directory)
