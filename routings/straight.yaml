name: straight
description: "straight routing: the cable runs parallel to the backbone"
robot: paper_robot.yaml
routing:
  phi: 0    # degrees per segment; one number = all segments
