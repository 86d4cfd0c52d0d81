# Experiment 1 (paper, sec. IV-A): the robot learns to topple a cup.
# One exploratory option, a random walk over the 10 x 5 pose grid; the cup stands near cell (2, 2) (the
# simulator's cup home). Curious Dr. MISFA trains one IncSFA + ROC module on the stream until its
# estimation error falls below delta, freezes it, and builds the topple skill on it.
#
#   skillab run configs/experiment/topple.yaml                       # the Bullet humanoid (default)
#   skillab run configs/experiment/topple.yaml simulator=grid renderer=sketch roadmap=grid_trm
#
# On the bullet world the view (gaze 3 cm east of the cup's home, 30 degrees) and the table shade 0.55 come
# from configs/simulator/bullet.yaml (measured in core/src/pipeline/README.md). The robot starts with its
# hand open; skills plan on the cell and the hand command, so the topple skill learns to close, then push.
# The report is <out>/report.html. Every pipeline key is listed with its default; see
# core/src/pipeline/README.md for what each one does and why the defaults are what they are.
defaults:
  simulator: bullet      # Bullet humanoid at a table with a cup and an interactor; gaze fixed on the table
  renderer: osmesa       # two 100 x 75 gray eye images, I = 15000
  roadmap: nes_trm       # xNES task-relevant roadmap, cached
  encoder: incsfa        # CCIPCA (at most 10 whitening dims, FINDINGS.md) + MCA, J = 1
  clusterer: roc         # N_max = 3, beta = 0.01
  learner: lspi          # model-based LSPI (internal policy and skill policy)
seed: 0
name: topple

options:
  - name: random_walk
    kind: random_walk    # the six actions uniformly
    timeout: 20          # tau: steps per execution = the curiosity reward's window

curiosity:
  delta: 0.3             # freeze threshold on the smoothed estimation error (paper: 0.3)
  gate_delta: 0.6        # a frozen module takes a window whose mean error is below this (README)
  eta: 0.2               # R^I <- (1 - eta) R^I + eta * reward (the paper gives no value)
  epsilon: 1.0           # initial epsilon of the epsilon-greedy internal policy (paper)
  epsilon_decay: 0.995   # epsilon <- epsilon * decay per iteration (paper)
  gamma: 0.9             # discount of the internal stay/switch MDP
  error_smoothing: 0.01  # rate of the moving average of xi compared with delta (time constant 100 samples)
  min_samples: 5000      # no module freezes before it trained on this many samples (was 2000: on the bullet
                         # world IncSFA's feature is still changing then; README, defaults)
  structure_window: 1000 # recent outputs the two-cluster check looks at
  min_share: 0.1         # each of the two main clusters holds at least 10 % of them (was 0.03: on the bullet
                         # world a module froze on a 4 % / 95 % split that encoded nothing; the cup is
                         # toppled 27 % (grid) to 40-60 % (bullet) of the time)
  min_separation: 1.0    # and their centres lie at least 1.0 apart (unit-variance feature)
  min_contrast: 5.0      # and 5 times as far apart as the outputs' mean distance to their centre
  levels: split          # the two levels those tests and the skill's quantizer look at: the best two-group
                         # split of the recent outputs (or: clusters, the clusterer's two main centres;
                         # split: cup_toppled >= 0.9 on 12 of 15 seeds, skills 84-93 %; clusters: 11 of
                         # 15, skills 21-99 %; pipeline README)
  min_option_share: 0.8  # and 80 % of them came from one option (the module encodes one stream)
  max_flip_rate: 0.05    # and consecutive outputs switch between the two clusters at most 5 % of the time
  restart_samples: 10000 # replace an adaptive module that trained this long without freezing (0: never). Was 0:
                         # on the bullet world one early outlier left a ROC prototype with a stale error
                         # of ~15, so the smoothed error never fell below delta (README, defaults)
  max_samples: 40000     # give up after this many curiosity samples
  target_modules: 1      # stop once one new module is frozen
  extra_iterations: 0
  start: null            # the hand's start cell [x, y]; null: drawn from the seed

skills:
  build: true
  quantizer: threshold   # midpoint between the two main cluster centres (or: sign)
  hysteresis: 0.5        # the state changes only past halfway from the midpoint to the other centre
  reward: change         # eq. (6) ||y(t) - y(t-1)|| counted on feature-state changes (or: raw, quantized)
  terminal: true         # a feature-state change ends the option (modelled as an absorbing state)
  hand_state: true       # the skill's state is cell x hand command (open / closed) x feature state
  hand_motion: false     # true (the default, which the grasp needs): a closed hand is two states, "closed on
                         # the spot" and "closed, the arm moved since". For toppling it splits the data:
                         # bullet seeds 0-14 gave skills of 80-92 % (>= 90 % on 6) against 84-93 % (9)
  reward_prior: 0        # pseudo-visits of zero reward per (s, a) in the mean eq. (6) reward
  persistence: 10        # a new feature state counts only after it held 10 steps: the arm passing over the
                         # cup hides it for 1-8 steps, which reads as "toppled" (README, defaults)
  logged_samples: 500    # the option's latest logged (s, a, s', y) samples that enter the models
  extra_samples: 5000    # further samples of the option under the frozen abstraction
  gamma: 0.9             # discount of the skill MDP
  timeout: 30            # the skill terminates on a feature-state change or after this many steps

evaluation:
  enabled: true
  samples: 4000          # fresh exploration run each abstraction is scored on
  episodes: 100          # skill episodes from random initiation states, cell and hand drawn (and as many
                         # random-walk episodes from the same states)
  random_walk: true      # also score each abstraction on a fresh random walk (when its option is not one)
  horizon: 0             # steps per episode; 0: the skill's timeout
  min_minority: 0.005    # labels rarer than this in the run cannot be matched

abstractions:
  load: null             # a run directory, abstraction or skill to start with (see grasp.yaml)

output:
  samples_csv: true
  figures: true
