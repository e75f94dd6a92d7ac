name: arm
urdf: arm.urdf
tip: fore
gravity: [0, 0, -9.81]
limits:
  shoulder: {qdd: 5}
  elbow: {qdd: 5}
