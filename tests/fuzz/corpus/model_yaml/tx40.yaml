# Staubli TX40: modified DH and transmissions as published with the real
# recording (see README.md).
name: tx40
dh: modified
gravity: [0, 0, -9.81]
joints:
  - {name: j1, type: revolute, a: 0,     alpha: 0,     d: 0,     theta: 0,
     limits: {q: [-3.14, 3.14], qd: 5.0, qdd: 20.0, tau: 120}}
  - {name: j2, type: revolute, a: 0,     alpha: -pi/2, d: 0,     theta: -pi/2,
     limits: {q: [-2.18, 2.18], qd: 5.0, qdd: 20.0, tau: 120}}
  - {name: j3, type: revolute, a: 0.225, alpha: 0,     d: 0.035, theta: pi/2,
     limits: {q: [-2.44, 2.44], qd: 5.0, qdd: 20.0, tau: 60}}
  - {name: j4, type: revolute, a: 0,     alpha: pi/2,  d: 0.225, theta: 0,
     limits: {q: [-4.71, 4.71], qd: 7.0, qdd: 30.0, tau: 15}}
  - {name: j5, type: revolute, a: 0,     alpha: -pi/2, d: 0,     theta: 0,
     limits: {q: [-2.01, 2.36], qd: 7.0, qdd: 30.0, tau: 15}}
  - {name: j6, type: revolute, a: 0,     alpha: pi/2,  d: 0,     theta: pi,
     limits: {q: [-4.71, 4.71], qd: 10.0, qdd: 40.0, tau: 8}}
drive: [rotor_inertia, viscous, coulomb, offset]
transmission:
  # q_motor = Nq q_joint: Nq = diag(N) and motor 6 also turns with joint 5.
  gear_ratios: [32, 32, 45, -48, 45, 32]
  couplings:
    - {motor: 6, joint: 5, ratio: 32}
parameters:
  # Plausible values for a 27 kg arm of this size (see README).
  links:
    - {mass: 6.0, com: [0, 0.02, -0.08],    inertia: [0.06, 0, 0.06, 0, 0, 0.04]}
    - {mass: 5.5, com: [0.11, 0, 0.12],     inertia: [0.01, 0, 0.06, 0, 0, 0.06]}
    - {mass: 2.5, com: [0, -0.01, 0.01],    inertia: [0.02, 0, 0.02, 0, 0, 0.01]}
    - {mass: 1.6, com: [0, 0, -0.08],       inertia: [0.008, 0, 0.008, 0, 0, 0.002]}
    - {mass: 0.5, com: [0, 0.01, 0],        inertia: [0.0006, 0, 0.0006, 0, 0, 0.0004]}
    - {mass: 0.2, com: [0, 0, 0.02],        inertia: [0.0001, 0, 0.0001, 0, 0, 0.0001]}
  drive:   # [Ia, fv, fc, fo] joint side
    - [0.80, 8.1, 6.0, 0.2]
    - [0.80, 5.5, 7.5, 0.1]
    - [0.45, 2.0, 5.0, 0.1]
    - [0.05, 1.0, 2.0, 0.0]
    - [0.05, 1.5, 2.5, 0.0]
    - [0.03, 0.6, 1.0, 0.0]
