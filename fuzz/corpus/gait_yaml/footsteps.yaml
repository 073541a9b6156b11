footsteps:
  steps: 4
  first_swing: right
