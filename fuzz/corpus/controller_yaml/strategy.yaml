strategy: tr
planning_start: estimated
