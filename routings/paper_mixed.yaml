name: paper_mixed
description: "30, 30, 30, 30, 0, -30, -30, -30, -30 (the paper's Fig. 12)"
robot: paper_robot.yaml
routing:
  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]    # degrees per segment; one number = all segments
