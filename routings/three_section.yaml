name: three_section
description: >
  A three-section robot with nine cables: three end at disk 4 (section 1), three at disk 8
  (section 2) and three at the tip (section 3), 120 degrees apart in each section and turned
  by a hole from one section to the next. -d and -t choose which cables are held or pulled.
robot:
  L0: 240
  n: 12
  a: 8
  holes: 12
  E: 54000              # MPa (nitinol backbone)
  backbone_diameter: 1.4
  nu: 0.3
cables:
  - {name: s1a, start_hole: 0, phi: 0, end_disk: 4}
  - {name: s1b, start_hole: 4, phi: 0, end_disk: 4}
  - {name: s1c, start_hole: 8, phi: 0, end_disk: 4}
  - {name: s2a, start_hole: 1, phi: 0, end_disk: 8}
  - {name: s2b, start_hole: 5, phi: 0, end_disk: 8}
  - {name: s2c, start_hole: 9, phi: 0, end_disk: 8}
  - {name: s3a, start_hole: 2, phi: 0}
  - {name: s3b, start_hole: 6, phi: 0}
  - {name: s3c, start_hole: 10, phi: 0}
