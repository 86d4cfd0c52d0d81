# Seeds x the freezing threshold δ for the topple experiment: 3 values of δ, 10 seeds each (30 runs).
#   skillab sweep configs/sweeps/topple_seeds_delta.yaml --dry-run        # list the runs
#   skillab sweep configs/sweeps/topple_seeds_delta.yaml -j 2             # run them here
#   skillab sweep configs/sweeps/topple_seeds_delta.yaml --backend slurm  # as a Slurm job array
# On the fast grid world instead of Bullet (command-line overrides refine the spec):
#   skillab sweep configs/sweeps/topple_seeds_delta.yaml simulator=grid renderer=sketch roadmap=grid_trm
# Results: sweeps/topple_seeds_delta/{results.csv,summary.csv,plots/,index.html}.
name: topple_seeds_delta
base: ../experiment/topple.yaml   # relative to this file
overrides: []                     # applied to every run, e.g. [curiosity.iterations=2000]
grid:
  curiosity.delta: [0.2, 0.3, 0.4]   # ξ threshold below which the adaptive module is frozen (paper: 0.3)
seeds: range(0, 10)                  # seed = 0 .. 9 (stop excluded); grouped over in summary.csv
resources:                           # Slurm, per run (ignored by the local backend)
  time: "02:00:00"
  cpus_per_task: 1
  mem: 4G
