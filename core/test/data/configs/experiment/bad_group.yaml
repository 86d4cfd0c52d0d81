encoder: test_goood
