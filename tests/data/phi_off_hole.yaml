robot:
  L0: 180
  n: 9
  a: 8
  holes: 12
routing:
  phi:
    - 30
    - 30
    - 25
    - 30
    - 0
    - 0
    - 0
    - 0
    - 0
