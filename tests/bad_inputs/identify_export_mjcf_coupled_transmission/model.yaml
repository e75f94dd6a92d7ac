# PUMA 560: Corke's standard DH (Robotics Toolbox mdl_puma560) with the
# inertial parameters of Armstrong, Khatib and Burdick (1986) as listed there.
name: puma560
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {name: j1, type: revolute, a: 0,      alpha: pi/2,  d: 0,       theta: 0,
     limits: {q: [-2.7925, 2.7925], qd: 2.0, qdd: 8.0, tau: 97.6}}
  - {name: j2, type: revolute, a: 0.4318, alpha: 0,     d: 0,       theta: 0,
     limits: {q: [-0.7854, 3.9270], qd: 2.0, qdd: 8.0, tau: 186.4}}
  - {name: j3, type: revolute, a: 0.0203, alpha: -pi/2, d: 0.15005, theta: 0,
     limits: {q: [-3.9270, 0.7854], qd: 2.5, qdd: 10.0, tau: 89.4}}
  - {name: j4, type: revolute, a: 0,      alpha: pi/2,  d: 0.4318,  theta: 0,
     limits: {q: [-1.9199, 2.9671], qd: 4.5, qdd: 20.0, tau: 24.2}}
  - {name: j5, type: revolute, a: 0,      alpha: -pi/2, d: 0,       theta: 0,
     limits: {q: [-1.7453, 1.7453], qd: 4.5, qdd: 20.0, tau: 20.1}}
  - {name: j6, type: revolute, a: 0,      alpha: 0,     d: 0,       theta: 0,
     limits: {q: [-4.6426, 4.6426], qd: 4.5, qdd: 20.0, tau: 21.3}}
drive: [rotor_inertia, viscous, coulomb]
parameters:
  # Centre of mass in frame i [m], inertia about it [Ixx, Ixy, Iyy, Ixz, Iyz, Izz].
  links:
    - {mass: 0,    com: [0, 0, 0],               inertia: [0.175, 0, 0.35, 0, 0, 0.175]}
    - {mass: 17.4, com: [-0.3638, 0.006, 0.2275], inertia: [0.13, 0, 0.524, 0, 0, 0.539]}
    - {mass: 4.8,  com: [-0.0203, -0.0141, 0.070], inertia: [0.066, 0, 0.086, 0, 0, 0.025]}   # Izz3 raised, see README
    - {mass: 0.82, com: [0, 0.019, 0],            inertia: [1.8e-3, 0, 1.3e-3, 0, 0, 1.8e-3]}
    - {mass: 0.34, com: [0, 0, 0],                inertia: [0.3e-3, 0, 0.4e-3, 0, 0, 0.3e-3]}
    - {mass: 0.09, com: [0, 0, 0.032],            inertia: [0.15e-3, 0, 0.15e-3, 0, 0, 0.04e-3]}
  # Joint side [Ia, fv, fc, fo]: Ia = Jm G^2, fv = B G^2, fc = mean |Tc| |G|.
  drive:
    - [0.784,  5.802,  25.98, 0]
    - [2.325,  9.497,  10.62, 0]
    - [0.5769, 3.98,   6.364, 0]
    - [0.1908, 0.4116, 1.068, 0]
    - [0.1707, 0.4273, 0.8544, 0]
    - [0.1941, 0.2158, 0.5544, 0]
transmission:
  gear_ratios: [1, 1, 1, 1, 1, 1]
  couplings:
    - {motor: 6, joint: 5, ratio: 0.5}
