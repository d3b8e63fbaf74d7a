name: paper_phi30
description: "phi = 30 degrees in all 9 segments (the paper's Fig. 10)"
robot: paper_robot.yaml
routing:
  phi: 30    # degrees per segment; one number = all segments
