scale: {torque: 1000}
