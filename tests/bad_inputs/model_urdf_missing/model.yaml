name: x
urdf: nowhere.urdf
