encoder: test_throws
