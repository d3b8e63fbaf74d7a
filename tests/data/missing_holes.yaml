robot:
  L0: 180
  n: 9
  a: 8
routing:
  phi: 0
