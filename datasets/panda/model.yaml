# Franka Emika Panda: modified DH from the manufacturer's documentation.
name: panda
dh: modified
gravity: [0, 0, -9.81]
# Collision capsules (link frames, m): rough bounds of the arm's shells,
# for excite --self-collision; the base's below.
base:
  collision: {a: [0, 0, 0.05], b: [0, 0, 0.12], radius: 0.09}
joints:
  - {name: j1, type: revolute, a: 0,       alpha: 0,     d: 0.333, theta: 0,
     limits: {q: [-2.8973, 2.8973], qd: 2.175, qdd: 15.0, tau: 87},
     collision: {a: [0, 0, -0.19], b: [0, 0, -0.06], radius: 0.06}}
  - {name: j2, type: revolute, a: 0,       alpha: -pi/2, d: 0,     theta: 0,
     limits: {q: [-1.7628, 1.7628], qd: 2.175, qdd: 7.5, tau: 87},
     collision: {a: [0, -0.04, 0], b: [0, -0.20, 0], radius: 0.06}}
  - {name: j3, type: revolute, a: 0,       alpha: pi/2,  d: 0.316, theta: 0,
     limits: {q: [-2.8973, 2.8973], qd: 2.175, qdd: 10.0, tau: 87},
     collision: {a: [0, 0, -0.10], b: [0.0825, 0, 0], radius: 0.06}}
  - {name: j4, type: revolute, a: 0.0825,  alpha: pi/2,  d: 0,     theta: 0,
     limits: {q: [-3.0718, -0.0698], qd: 2.175, qdd: 12.5, tau: 87},
     collision: {a: [0, 0, 0], b: [-0.0825, 0.10, 0], radius: 0.06}}
  - {name: j5, type: revolute, a: -0.0825, alpha: -pi/2, d: 0.384, theta: 0,
     limits: {q: [-2.8973, 2.8973], qd: 2.61, qdd: 15.0, tau: 12},
     collision: {a: [0, 0, -0.26], b: [0, 0, -0.10], radius: 0.05}}
  - {name: j6, type: revolute, a: 0,       alpha: pi/2,  d: 0,     theta: 0,
     limits: {q: [-0.0175, 3.7525], qd: 2.61, qdd: 20.0, tau: 12},
     collision: {a: [0, 0, -0.02], b: [0.088, 0, 0], radius: 0.05}}
  - {name: j7, type: revolute, a: 0.088,   alpha: pi/2,  d: 0,     theta: 0,
     limits: {q: [-2.8973, 2.8973], qd: 2.61, qdd: 20.0, tau: 12},
     collision: {a: [0, 0, 0.02], b: [0, 0, 0.10], radius: 0.045}}
drive: [rotor_inertia, viscous, coulomb]
parameters:
  # Approximately the identified values of Gaz et al. (2019): centre of
  # mass in frame i [m] and inertia about it [Ixx, Ixy, Iyy, Ixz, Iyz, Izz].
  links:
    - {mass: 4.970684, com: [0.003875, 0.002081, -0.04762],
       inertia: [0.70337, -0.000139, 0.70661, 0.006772, 0.019169, 0.009117]}
    - {mass: 0.646926, com: [-0.003141, -0.02872, 0.003495],
       inertia: [0.007962, -0.003925, 0.02811, 0.010254, 0.000704, 0.025995]}
    - {mass: 3.228604, com: [0.027518, 0.039252, -0.066502],
       inertia: [0.037242, -0.004761, 0.036155, -0.011396, -0.012805, 0.01083]}
    - {mass: 3.587895, com: [-0.05317, 0.104419, 0.027454],
       inertia: [0.025853, 0.007796, 0.019552, -0.001332, 0.008641, 0.028323]}
    - {mass: 1.225946, com: [-0.011953, 0.041065, -0.038437],
       inertia: [0.035549, -0.002117, 0.029474, -0.004037, 0.000229, 0.008627]}
    - {mass: 1.666555, com: [0.060149, -0.014117, -0.010517],
       inertia: [0.001964, 0.000109, 0.004354, -0.001158, 0.000341, 0.005433]}
    - {mass: 0.735522, com: [0.010517, -0.004252, 0.061597],
       inertia: [0.012516, -0.000428, 0.010027, -0.001196, -0.000741, 0.004815]}
  drive:   # plausible values [Ia, fv, fc, fo]
    - [0.10, 0.30, 0.50, 0]
    - [0.10, 0.30, 0.50, 0]
    - [0.08, 0.25, 0.40, 0]
    - [0.08, 0.25, 0.40, 0]
    - [0.03, 0.10, 0.20, 0]
    - [0.03, 0.10, 0.20, 0]
    - [0.03, 0.10, 0.15, 0]
