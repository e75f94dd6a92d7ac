# UArm II: the lecture's 3-link planar arm, a1 = a2 = a3 = 0.20 m, gravity
# parallel to the joint axes (the arm moves in a horizontal plane).
name: uarm2
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {name: j1, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 3.0, qdd: 20.0, tau: 5.0},
     collision: [{a: [0, 0, 0], radius: 0.03}]}
  - {name: j2, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 3.0, qdd: 20.0, tau: 3.0}}
  - {name: j3, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 4.0, qdd: 25.0, tau: 1.5}}
drive: [rotor_inertia, viscous, coulomb]
parameters:
  # Plausible values for a small hobby arm: aluminium links with a servo at
  # the proximal end (centre of mass nearer the joint than mid-length).
  links:
    - {mass: 0.30, com: [-0.12, 0, 0.005], inertia: [0.0001, 0, 0.0012, 0, 0, 0.0012]}
    - {mass: 0.25, com: [-0.11, 0.002, 0.004], inertia: [0.00008, 0, 0.0009, 0, 0, 0.0009]}
    - {mass: 0.12, com: [-0.09, 0, 0.002], inertia: [0.00004, 0, 0.0004, 0, 0, 0.0004]}
  drive:
    - [0.002, 0.02, 0.05, 0]
    - [0.0015, 0.015, 0.04, 0]
    - [0.001, 0.01, 0.03, 0]
