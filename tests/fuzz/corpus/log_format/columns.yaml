columns: [t, a1, a2, a3, a4, a5, a6, e1, e2, e3, e4, e5, e6]
delimiter: ";"
time: [0]
position: a{i}
torque: "e{i}|effort{i}"
joint_order: [j1, j2, j3, j4, j5, j6]
position_offsets: [0, 0, 0, 0, 0, 0.5]
degrees: true
ignore_unknown_columns: true
