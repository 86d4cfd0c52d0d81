# Learner `value_iteration`: exact value iteration, the reference for `lspi` and its swap.
plugin: value_iteration
tolerance: 1.0e-12      # stop when max |Q_k+1 - Q_k| <= tolerance * max(1, max |Q|); 1e-15..1e-2
max_iterations: 1000000 # sweeps at most
tie_tolerance: 1.0e-9   # Q values within tie_tolerance * max(1, |best|) of the best tie; the lowest action wins
unvisited: self_loop    # (s, a) with no data: self_loop = stays in s, reward 0; exclude = never chosen
                        # while s has an action with data (valued as self_loop)
polish: true            # finish with an exact evaluation of the greedy policy (one S x S linear solve)
