name: two_section
description: >
  A two-section robot as built (the benchmark robot of Rao et al. 2021): three cables end at
  disk 5 (section 1), three at the tip (section 2), 120 degrees apart in each section. The
  tip load is an example payload; -d and -t choose which cables are held or pulled.
robot:
  L0: 200
  n: 10
  a: 8
  holes: 12
  E: 54000              # MPa (nitinol backbone)
  backbone_diameter: 1.4
  nu: 0.3
cables:
  - {name: s1a, start_hole: 3, phi: 0, end_disk: 5}
  - {name: s1b, start_hole: 11, phi: 0, end_disk: 5}
  - {name: s1c, start_hole: 7, phi: 0, end_disk: 5}
  - {name: s2a, start_hole: 1, phi: 0}
  - {name: s2b, start_hole: 5, phi: 0}
  - {name: s2c, start_hole: 9, phi: 0}
loads:
  tip_force_N: [0, 0, -0.02]    # a 2 g payload at the tip
