plugin: test_throws
gain: 1.0
