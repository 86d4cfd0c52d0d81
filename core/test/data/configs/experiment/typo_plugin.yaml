encoder:
  plugin: test_good
  gain: 1.0
  gian: 2.0
