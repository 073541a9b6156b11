patient:
  mass: 75.0
  height: 1.8
