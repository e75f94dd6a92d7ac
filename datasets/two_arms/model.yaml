# The tree of arm.urdf: the head, both arms and the left finger, all moved
# together (depth first from the torso, a link's joints by name). The URDF
# has no acceleration limits; they are given here.
name: two_arms
urdf: arm.urdf
gravity: [0, 0, -9.81]
drive: [viscous]
limits:
  head_pan: {qdd: 4.0}
  left_shoulder_yaw: {qdd: 4.0}
  left_shoulder_pitch: {qdd: 4.0}
  left_elbow: {qdd: 6.0}
  left_finger_joint: {qdd: 2.0}
  right_shoulder_yaw: {qdd: 4.0}
  right_shoulder_pitch: {qdd: 4.0}
  right_elbow: {qdd: 6.0}
