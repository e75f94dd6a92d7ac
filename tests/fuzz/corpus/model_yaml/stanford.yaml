# Stanford arm: Corke's standard DH (mdl_stanford); joint 3 is prismatic.
name: stanford
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {name: j1, type: revolute,  a: 0,      alpha: -pi/2, d: 0.412, theta: 0,
     limits: {q: [-2.96, 2.96], qd: 2.0, qdd: 8.0, tau: 80}}
  - {name: j2, type: revolute,  a: 0,      alpha: pi/2,  d: 0.154, theta: 0,
     limits: {q: [-1.75, 1.75], qd: 2.0, qdd: 8.0, tau: 80}}
  - {name: j3, type: prismatic, a: 0.0203, alpha: 0,     d: 0,     theta: -pi/2,
     limits: {q: [0.30, 0.96], qd: 0.5, qdd: 3.0, tau: 300}}
  - {name: j4, type: revolute,  a: 0,      alpha: -pi/2, d: 0,     theta: 0,
     limits: {q: [-2.96, 2.96], qd: 3.0, qdd: 15.0, tau: 20}}
  - {name: j5, type: revolute,  a: 0,      alpha: pi/2,  d: 0,     theta: 0,
     limits: {q: [-1.75, 1.75], qd: 3.0, qdd: 15.0, tau: 20}}
  - {name: j6, type: revolute,  a: 0,      alpha: 0,     d: 0.263, theta: 0,
     limits: {q: [-2.96, 2.96], qd: 3.0, qdd: 15.0, tau: 10}}
drive: [rotor_inertia, viscous, coulomb]
parameters:
  # Plausible values (see README): masses after Paul (1981), centres of mass
  # and inertias chosen for links of the arm's dimensions.
  links:
    - {mass: 9.29, com: [0, 0.0175, -0.1105], inertia: [0.276, 0, 0.255, 0, 0, 0.071]}
    - {mass: 5.01, com: [0, -0.1054, 0],      inertia: [0.108, 0, 0.018, 0, 0, 0.100]}
    - {mass: 4.25, com: [0, 0, -0.6447],      inertia: [2.51, 0, 2.51, 0, 0, 0.006]}
    - {mass: 1.08, com: [0, 0.0092, -0.0054], inertia: [0.002, 0, 0.001, 0, 0, 0.001]}
    - {mass: 0.63, com: [0, 0.0566, 0.0003],  inertia: [0.003, 0, 0.0004, 0, 0, 0.003]}
    - {mass: 0.51, com: [0, 0, 0.1554],       inertia: [0.013, 0, 0.013, 0, 0, 0.0003]}
  drive:
    - [0.95, 3.0, 4.0, 0]
    - [0.95, 3.0, 4.0, 0]
    - [2.0,  20.0, 15.0, 0]
    - [0.05, 0.3, 0.5, 0]
    - [0.05, 0.3, 0.5, 0]
    - [0.05, 0.2, 0.3, 0]
