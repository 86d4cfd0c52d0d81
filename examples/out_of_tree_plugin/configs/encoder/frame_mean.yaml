# The group file of the frame_mean encoder: `encoder: frame_mean` in an experiment picks it, and the
# encoder conformance suite creates the plugin from it.
plugin: frame_mean
min_std: 1.0e-6   # floor for the standard deviation s
