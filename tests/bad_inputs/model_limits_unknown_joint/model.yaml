name: a
urdf: arm.urdf
gravity: [0, 0, -9.81]
limits:
  j2: {qdd: 5}
