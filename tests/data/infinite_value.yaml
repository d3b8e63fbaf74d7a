robot:
  L0: 180
  n: 9
  a: .inf
  holes: 12
routing:
  phi: 0
