planned_transfer:
  pace_min: 0.5
