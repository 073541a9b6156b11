name: tiny
cases: 2
seed: 1
steps: 2
strategies: [op]
