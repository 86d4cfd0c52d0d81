# The working test encoder: y = gain * x[0].
plugin: test_good
gain: 1.0
