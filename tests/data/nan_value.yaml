robot:
  L0: .nan
  n: 9
  a: 8
  holes: 12
routing:
  phi: 0
