, a6, e1, e2}"
oint_order: [j1, j2, j3, j;"
time: [0]
position: a{i}
torque: "e{i}|effort{i}"
oint_order: [j1, j2, j3, j4, j5, j6]
position_offsets: [0, 0, 0, 0, 0, 0.5]
degrees: true
ignore_unknown_columns: true
