# Component comparison on the kinematic grid world: encoder x clusterer x learner, 3 seeds each
# (2 x 2 x 2 x 3 = 24 runs). Each line of `grid:` is a config group choice, as on the command line
# (encoder=batch_sfa); the groups' files are configs/<kind>/<name>.yaml.
#   skillab sweep configs/sweeps/components.yaml --dry-run
#   skillab sweep configs/sweeps/components.yaml -j 2
name: components
base: ../experiment/topple.yaml
overrides:                # the grid world: no physics, procedural drawing, trivial roadmap
  simulator: grid
  renderer: sketch
  roadmap: grid_trm
grid:
  encoder: [incsfa, batch_sfa]            # slow-feature abstraction: incremental or batch SFA
  clusterer: [roc, online_kmeans]         # robust online clustering or online k-means
  learner: [lspi, value_iteration]        # model-based LSPI or value iteration
seeds: 3                                  # seeds 0, 1, 2
resources:
  time: "00:30:00"
  cpus_per_task: 1
  mem: 2G
