robot:
  L0: 180
  n: 9
  a: 8
  holes: 12
cables:
  - name: A
    start_hole: 0
    phi: 0
  - name: B
    start_hole: 3
    phi: 0
    pull_scale: -0.5
