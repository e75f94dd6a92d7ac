torque: tau_J{i}
