time: null
sample_period: 0.002
position: [1, 2, 3, 4, 5, 6]
current: actual_current_{i0}
torque_constants: [0.125, 0.125, 0.125, 0.1, 0.1, 0.1]
motor_side: false
