plugin: test_good
gain: 2.0
