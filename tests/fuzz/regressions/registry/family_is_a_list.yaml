world:
  tag: {family: [36h11], id: 0, size: 0.08}
