# Uses the out-of-tree encoder; run `SKILLAB_PLUGIN_PATH=build skillab validate example.yaml`.
encoder:
  plugin: frame_mean
  min_std: 1.0e-6
