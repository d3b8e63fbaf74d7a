robot:
  L0: 1.8e2
  n: 011
  a: 8_0e-1
  holes: 12
routing:
  phi: 30
