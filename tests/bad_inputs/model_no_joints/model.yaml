name: empty
dh: standard
joints: []
