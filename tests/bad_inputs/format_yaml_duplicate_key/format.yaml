torque: tau{i}
torque: effort{i}
