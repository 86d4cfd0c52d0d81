# Encoder stage `histogram`: per-camera gray-level histograms, as shares of each image's pixels. Learns
# nothing; meant as the first stage of a chain (configs/encoder/histogram_incsfa.yaml).
plugin: histogram
parts: 2                    # equal consecutive parts of the input, one per camera image; 1..64
bins: 32                    # bins per part (the stand-in world's choice: docs/stand-in-world.md); 2..4096
range: [0, 1]               # gray values binned, [low, high]; values outside go to the edge bins
binning: hard               # hard: each value in its bin; linear: split between the two nearest bin centres
