# A test encoder group with a key the others lack (offset), for the swap test.
plugin: test_good
gain: 1.0
offset: 0.5
