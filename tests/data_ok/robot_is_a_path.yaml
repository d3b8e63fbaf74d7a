robot: robot_by_path.yaml
