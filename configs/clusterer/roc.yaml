# Clusterer `roc`: robust online clustering of the slow-feature output y (paper, sec. II-A/B). Per
# input: the nearest prototype stores its estimation error ||y - v|| and moves towards y, the two
# closest prototypes merge when there are max_clusters, and a new prototype is made at y.
plugin: roc
max_clusters: 3         # N_max (paper: 3), counting the prototype made at the latest input; 2..1000
amnesic_rate: 0.01      # beta (paper: 0.01), in [0, 1): every weight is multiplied by (1 - beta) per input
new_weight: 1.0         # weight of the prototype made at the latest input (samples' worth), > 0
error_nodes: module     # module: the module is one node, total = the latest input's error (a prototype no longer
                        # visited keeps no stale error; plugins/roc/README.md); prototypes: each prototype is a
                        # node storing its last error, total = their sum
