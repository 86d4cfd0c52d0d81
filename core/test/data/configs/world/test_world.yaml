# A world shared by experiments: rules for whichever encoder is chosen.
encoder:
  gain: 2.0
  offset: 0.5
  when:
    test_throws: {gain: 8.0}
