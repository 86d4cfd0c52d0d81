encoder:
  plugin: test_good
  gain: -1
