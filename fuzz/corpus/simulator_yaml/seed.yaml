noise:
  seed: 3
