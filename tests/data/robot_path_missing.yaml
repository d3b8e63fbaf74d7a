robot: nowhere.yaml
routing:
  phi: 0
