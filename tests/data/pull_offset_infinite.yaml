robot:
  L0: 180
  n: 9
  a: 8
  holes: 12
routing:
  phi: 30
  pull_offset_mm: .inf
