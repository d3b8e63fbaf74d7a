robot:
  L0: 180
  n: 9
  a: 8
  a: 9
  holes: 12
routing:
  phi: 0
