defaults:
  encoder: test_good
encoder:
  gain: 3.5
