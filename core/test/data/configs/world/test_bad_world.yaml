# A world file may hold plugin sections only.
encoder: {gain: 2.0}
curiosty: {delta: 0.1}
