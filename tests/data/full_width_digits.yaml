robot:
  L0: 180
  n: 9
  a: ８
  holes: 12
routing:
  phi: 30
