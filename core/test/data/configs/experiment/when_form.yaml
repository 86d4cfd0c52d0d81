# Values for particular plugins: when.<plugin> applies only when that plugin is chosen.
defaults:
  encoder: test_good
encoder:
  gain: 3.5
  when:
    test_good: {gain: 4.5}
    test_throws: {gain: 9.0}
