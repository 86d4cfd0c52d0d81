encoder: test_good
seeed: 3
