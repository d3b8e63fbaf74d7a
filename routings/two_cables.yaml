name: two_cables
description: "two cables on the paper's robot: A straight, B helical (phi = 30) two holes further on"
robot: paper_robot.yaml
cables:
  - name: A          # letters, digits, _ and -; unique
    start_hole: 0    # the cable's hole in disk 0 (0 .. holes-1); hole 0 defines the x axis
    phi: 0           # as for one cable
  - name: B
    start_hole: 2    # never a hole another cable uses in the same disk
    phi: [30, 30, 30, 30, 30, 30, 30, 30, 30]
