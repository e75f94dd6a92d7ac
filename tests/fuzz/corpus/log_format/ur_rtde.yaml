preset: ur-rtde
time_scale: 1
scale: {position: 1, velocity: 1, acceleration: 1, torque: 1, current: 1}
