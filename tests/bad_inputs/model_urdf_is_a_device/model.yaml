name: z
urdf: /dev/zero
gravity: [0, 0, -9.81]
