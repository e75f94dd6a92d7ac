# UArm II: the lecture's 3-link planar arm, a1 = a2 = a3 = 0.20 m, gravity
# parallel to the joint axes (the arm moves in a horizontal plane).
name: uarm2
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {name: j1, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 3.0, qdd: 20.0, tau: 5.0}}
  - {name: j2, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 3.0, qdd: 20.0, tau: 3.0}}
  - {name: j3, type: revolute, a: 0.20, alpha: 0, d: 0, theta: 0,
     limits: {q: [-2.6, 2.6], qd: 4.0, qdd: 25.0, tau: 1.5}}
drive: [rotor_inertia, viscous, coulomb]
  # Plausible values for a small hobby arm: aluminium links with a servo at
  # the proximal end (centre of mass nearer the joint than mid-length).
