name: shared robot
robot: ../../routings/paper_robot.yaml
routing:
  phi: 30
