# The MJCF arm of arm.xml, from the world to its flange; the finger is held
# where the file draws it. Gravity, limits, armature, damping and
# frictionloss come from the MJCF; what MJCF cannot say is given here.
name: mjcf_arm
mjcf: arm.xml
tip: flange
limits:
  j1: {qd: 2.0, qdd: 8.0}
  j2: {qd: 2.0, qdd: 8.0}
  j3: {qd: 2.5, qdd: 10.0}
  j4: {qd: 3.0, qdd: 12.0}
  j5: {qd: 0.2, qdd: 1.0}
