robot: {L0: 180, n: 9, a: 8, holes: 12}
cables: []
