payload:
  mass: -1.0
  com: [0, 0, 0.1]
  inertia: [0.01, 0, 0.01, 0, 0, 0.01]
