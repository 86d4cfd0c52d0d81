# Roadmap `grid_trm`: the trivial roadmap of a world with no joints (the `grid` simulator): one node per
# cell of the simulator's task grid, at the cell's hand target, with an empty posture and zero error.
# It has no parameters and caches nothing. It refuses a chain with joints (use nes_trm for those).
plugin: grid_trm
