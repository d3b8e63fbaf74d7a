name: paper_phi60
description: "phi = 60 degrees in all 9 segments (the paper's Fig. 11)"
robot: paper_robot.yaml
routing:
  phi: 60    # degrees per segment; one number = all segments
