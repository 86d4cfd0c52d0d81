# A world group under the experiment's own values.
defaults:
  encoder: test_good
  world: test_world
encoder:
  offset: 0.25
