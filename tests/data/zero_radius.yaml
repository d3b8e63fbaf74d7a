robot:
  L0: 180
  n: 9
  a: 0
  holes: 12
routing:
  phi: 0
