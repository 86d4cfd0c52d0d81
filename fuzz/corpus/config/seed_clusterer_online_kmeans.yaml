# Clusterer `online_kmeans`: sequential k-means; the first k distinct inputs seed the centres, then the
# nearest centre stores its estimation error ||y - v|| and moves by learning_rate * (y - v).
plugin: online_kmeans
k: 3                    # number of centres, 1..1000 (3 = roc's max_clusters)
learning_rate: 0.01     # step of the winning centre towards y, in (0, 1] (0.01 = roc's amnesic_rate)
error_nodes: prototypes # prototypes: each centre stores its last error, total = their sum;
                        # module: the module is one node, total = the latest input's error
