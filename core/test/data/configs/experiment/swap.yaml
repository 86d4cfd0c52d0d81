# An experiment that chooses the encoder group test_extra (swapped by an override in a test).
encoder: test_extra
seed: 7
