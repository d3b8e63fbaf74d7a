robot:
  L0: 180
  n: 9
  a: 8
  holes: 12
routing:
  phi: [0, 0, 180, 0, 0, 0, 0, 0, 0]
