payload:
  frame: flange
  mass: 1.5
  com: [0, 0.01, 0.08]
  inertia: [0.004, 0, 0.004, 0, 0, 0.002]
