# The lecture's planar 2-link arm. Gravity lies in the plane of motion,
# along -y0. Links are slender rods with the centre of mass at mid-length.
name: planar2
dh: standard
gravity: [0, -9.81, 0]
joints:
  - {name: j1, type: revolute, a: 1.0, alpha: 0, d: 0, theta: 0,
     limits: {q: [-pi, pi], qd: 3.0, qdd: 20.0, tau: 100.0}}
  - {name: j2, type: revolute, a: 0.8, alpha: 0, d: 0, theta: 0,
     limits: {q: [-pi, pi], qd: 3.0, qdd: 20.0, tau: 50.0}}
drive: [rotor_inertia, viscous, coulomb]
parameters:
  # Centre of mass in link frame i (at the distal end of link i), inertia
  # about the centre of mass [Ixx, Ixy, Iyy, Ixz, Iyz, Izz].
  links:
    - {mass: 2.0, com: [-0.5, 0, 0], inertia: [0.001, 0, 0.16666666666666666, 0, 0, 0.16666666666666666]}
    - {mass: 1.5, com: [-0.4, 0, 0], inertia: [0.001, 0, 0.08, 0, 0, 0.08]}
  drive:   # [Ia, fv, fc, fo] per joint, joint side
    - [0.05, 0.2, 0.3, 0]
    - [0.03, 0.1, 0.2, 0]
