routing:
  phi: 0
