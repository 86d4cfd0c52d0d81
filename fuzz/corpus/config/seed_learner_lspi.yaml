# Learner `lspi`: model-based least-squares policy iteration (LSTD-Q with the model P, R, gamma).
# Tabular indicator features unless the caller gives a basis.
plugin: lspi
max_iterations: 100     # policy-iteration steps at most (1..1000000)
epsilon: 1.0e-10        # stop when ||w - w_old|| < epsilon (or when the policy is unchanged); >= 0
ridge: 1.0e-10          # relative ridge (times trace(A'A)/k) used only when A is singular; > 0
tie_tolerance: 1.0e-9   # Q values within tie_tolerance * max(1, |best|) of the best tie; the lowest action wins
unvisited: self_loop    # (s, a) with no data (row of P sums to 0): self_loop = stays in s, reward 0;
                        # exclude = valued the same, but never chosen while s has an action with data
