# Skill (target option) construction: the code's defaults, one per key (`defaults: {skills: default}`).
# Why each value is what it is: core/src/pipeline/README.md, "Skills" and "Defaults and why".
build: true            # build a skill for every new abstraction
quantizer: threshold   # midpoint between the two main cluster centres (or: means, sign)
hysteresis: 0.5        # the state changes only past halfway from the midpoint to the other centre
reward: change         # eq. (6) ||y(t) - y(t-1)|| counted on feature-state changes (or: raw, quantized)
terminal: true         # a feature-state change ends the option (modelled as an absorbing state)
hand_state: true       # the skill's state is cell x hand command x feature state
hand_motion: true      # a closed hand is two states: closed on the spot, closed and moved since
reward_prior: 0.0      # pseudo-visits of zero reward per (s, a) in the mean eq. (6) reward
persistence: 10        # a new feature state counts only after it held 10 steps
logged_samples: 500    # the option's latest logged (s, a, s', y) samples that enter the model
extra_samples: 5000    # further samples of the option under the frozen abstraction
practice_rounds: 0     # rounds of the skill's own episodes added to its model (measured: no gain)
practice_episodes: 30  # episodes per practice round
gamma: 0.9             # discount of the skill MDP
timeout: 30            # the skill terminates on a feature-state change or after this many steps
