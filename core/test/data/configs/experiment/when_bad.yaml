defaults:
  encoder: test_good
encoder:
  when:
    test_good: 4.5
