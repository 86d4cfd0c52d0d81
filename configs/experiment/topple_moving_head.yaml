# Experiment 1 in the paper's harder condition: the head (and so the view) moves with the arm pose, as on
# the iCub. FINDINGS.md measured that this hides the cup from linear slow features of raw pixels (the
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
# The report is <out>/report.html. Every pipeline key is listed with its default; see
# core/src/pipeline/README.md for what each one does and why the defaults are what they are.
defaults:
  simulator: bullet      # Bullet humanoid at a table with a cup and an interactor
  renderer: osmesa       # two 100 x 75 gray eye images, I = 15000
  roadmap: nes_trm       # xNES task-relevant roadmap, cached
  encoder: histogram_incsfa3_kurtosis  # chain: histogram (32 bins per eye) -> IncSFA (J = 3) ->
                                       # the lowest-kurtosis output
  clusterer: roc         # N_max = 3, beta = 0.01
  learner: lspi          # model-based LSPI (internal policy and skill policy)
seed: 0
name: topple_moving_head
simulator:
  when:                  # each world's own key for a head that moves with the pose
    bullet: {gaze: follow_pose}        # torso and head joints come from the roadmap's postures
    grid: {eyes: {gaze: follow_hand}}  # the head pans and tilts with the hand's cell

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
  min_samples: 2000      # no module freezes before it trained on this many samples
  structure_window: 1000 # recent outputs the two-cluster check looks at
  min_share: 0.03        # each of the two main clusters holds at least 3 % of them
  min_separation: 1.0    # and their centres lie at least 1.0 apart (unit-variance feature)
  min_contrast: 5.0      # and 5 times as far apart as the outputs' mean distance to their centre
  min_option_share: 0.8  # and 80 % of them came from one option (the module encodes one stream)
  max_flip_rate: 0.05    # and consecutive outputs switch between the two clusters at most 5 % of the time
  restart_samples: 0     # replace an adaptive module that trained this long without freezing (0: never)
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
  persistence: 10        # a new feature state counts only after it held 10 steps: the arm passing over the
                         # cup hides it for 1-8 steps, which reads as "toppled" (README, defaults)
  logged_samples: 500    # the option's latest logged (s, a, s', y) samples that enter the models
  extra_samples: 5000    # further samples of the option under the frozen abstraction
  gamma: 0.9             # discount of the skill MDP
  timeout: 30            # the skill terminates on a feature-state change or after this many steps

evaluation:
  enabled: true
  samples: 4000          # fresh exploration run each abstraction is scored on
  episodes: 100          # skill episodes from random initiation cells (and as many random-walk episodes)
  horizon: 0             # steps per episode; 0: the skill's timeout
  min_minority: 0.005    # labels rarer than this in the run cannot be matched

abstractions:
  load: null             # a run directory, abstraction or skill to start with (see grasp.yaml)

output:
  samples_csv: true
  figures: true
