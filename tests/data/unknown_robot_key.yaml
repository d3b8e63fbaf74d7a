robot:
  L0: 180
  n: 9
  a: 8
  holse: 12
routing:
  phi: 0
