# Curious Dr. MISFA's settings: the code's defaults, one per key (an experiment picks this group with
# `defaults: {curiosity: default}` and names only what it must: max_samples, target_modules). Why each
# value is what it is: core/src/pipeline/README.md, "Defaults and why".
delta: 0.3             # freeze threshold on the smoothed estimation error (paper: 0.3)
gate_delta: 0.0        # a frozen module takes a window whose mean error is below this (0: no gate)
assign_options: true   # the option a module was frozen on is assigned to it and not explored again
reward: order          # the order in the window: 1 - mean squared step / (2 variance) of the candidate's
                       # output before it trains on it (or: total, stream, progress: learning progress)
progress_windows: 4    # reward: progress: windows per half of the learning-progress comparison
modules: per_stream    # a candidate module per option, trained on its own stream only (or: shared, the
                       # paper's one adaptive module for every stream; the same with one option)
residual: false        # a new module learns on the frames with what the frozen modules' outputs explain
                       # taken out (a regression on its own stream), so it cannot find their features
                       # again
eta: 0.2               # R^I <- (1 - eta) R^I + eta * reward (the paper gives no value)
epsilon: 1.0           # initial epsilon of the epsilon-greedy internal policy (paper)
epsilon_decay: 0.995   # epsilon <- epsilon * decay per iteration (paper)
epsilon_min: 0.1       # epsilon never decays below this
epsilon_reset: false   # a freeze does not start epsilon again at `epsilon` (true: it does)
gamma: 0.9             # discount of the internal stay/switch MDP
error_smoothing: 0.01  # rate of the moving average of ξ compared with delta (time constant 100 samples)
min_samples: 5000      # no module freezes before it trained on this many samples
structure_window: 1000 # recent outputs the two-cluster check looks at
min_share: 0.1         # each of the two main clusters holds at least 10 % of them
min_separation: 1.0    # and their centres lie at least 1.0 apart (unit-variance feature)
min_option_share: 0.8  # and 80 % of them came from one option (the module encodes one stream)
max_flip_rate: 0.05    # and consecutive outputs switch between the two clusters at most 5 % of the time
min_contrast: 5.0      # and 5 times as far apart as the outputs' mean distance to their centre
min_information: 0.1   # last: the feature's own past tells at least this share of its entropy beyond what
                       # the robot knows (a copy of the robot's own state is refused)
information_given: self # what the robot knows there: its cell and hand (or: abstractions, those and the
                       # states of its frozen abstractions, so a copy of one is refused too)
information_window: 2000 # fresh steps of the option that test observes
levels: split          # the two levels come from the best two-group split of the recent outputs (or:
                       # clusters)
restart_samples: 10000 # replace an adaptive module that trained this long without freezing (0: never)
max_samples: 100000    # give up after this many curiosity samples
target_modules: 1      # stop once this many new modules are frozen (0: run to max_samples)
extra_iterations: 0    # iterations to run on after the target is reached
start: null            # the hand's start cell [x, y]; null: drawn from the seed
