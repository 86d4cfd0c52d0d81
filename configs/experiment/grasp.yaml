# Experiment 2 (paper, sec. IV-B): the robot learns to grasp the cup.
# Two exploratory options: the random walk and "biased-init & explore" (start near the cup at (2, 2),
# random-walk within one cell of it). The topple abstraction is in the abstraction set from the start:
# the random walk, the option it was learned on, is assigned to it and not explored again
# (curiosity.assign_options), and gating keeps toppling in explore_cup's windows from being learned again.
# The new module is meant to encode the grasp; it does not yet (core/src/pipeline/README.md, "Known
# problems": the topple abstraction reads a held cup as a toppled one).
#
# Start from a topple run (recommended, the paper's set-up):
#   skillab run configs/experiment/topple.yaml --out runs/topple
#   skillab run configs/experiment/grasp.yaml abstractions.load=runs/topple --out runs/grasp
# Without abstractions.load the run learns the topple abstraction first from the random walk alone (the
# biased option joins the internal state set once one module is frozen: after_modules: 1), then the grasp.
defaults:
  simulator: bullet
  renderer: osmesa
  roadmap: nes_trm
  encoder: incsfa
  clusterer: roc
  learner: lspi
seed: 0
name: grasp
simulator:
  when:
    # The interactor may act wherever the hand is (not only east of the cup), sooner, and also brings
    # home a cup that a grasp carried off and put down elsewhere: inside explore_cup's 3 x 3 cells a
    # cup left lying or standing away from home stayed there for good (pipeline README).
    # grasp_hold: upright keeps repeated grasps at the home cell working (20 of 20 instead of 5).
    bullet: {interactor_hand_cells: [0, 0, 9, 4], interactor_delay: [20, 60], interactor_returns: displaced,
             grasp_hold: upright}
    # The same rules on the grid world: an open hand enters the cup's cell from any side, only a
    # closed one knocks the cup over; the interactor acts anywhere and brings a displaced cup home.
    grid: {cup: {safe_approach: any}, interactor: {keep_out: [0, -1, 0, -1], delay: [20, 60], returns: displaced}}

options:
  - name: random_walk
    kind: random_walk
    timeout: 20
  - name: explore_cup
    kind: biased_explore # walk (unobserved) into the region, then random-walk inside it
    center: [2, 2]       # the cup's home cell
    radius: 1            # Chebyshev radius: the 3 x 3 cells around the cup
    timeout: 20
    after_modules: 1     # available once the abstraction set holds one module (the topple abstraction)
    hand_rule: carry     # a hand closed away from the centre holds still (a closed hand moved into the
                         # cup's cell knocks it over); one closed in the centre carries what it holds
                         # and opens only back there, so a grasped cup is moved around and put back

curiosity:
  delta: 0.3
  gate_delta: 0.3        # = δ, the paper's rule; the random walk's windows no longer reach the adaptive
                         # module at all (assign_options), and at 0.6 the topple module took 92 % of
                         # explore_cup's windows, grasps included
  eta: 0.2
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
  restart_samples: 0     # replace an adaptive module that trained this long without freezing (0: never)
  max_samples: 80000
  target_modules: 1      # one new module: the grasp (two when the topple module is learned here first)
  extra_iterations: 0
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
  load: null             # e.g. runs/topple (a topple run directory)

output:
  samples_csv: true
  figures: true
