robot: [1, 2
routing: {phi: 0}
