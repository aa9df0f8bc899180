objects:
  - name: {a: 1}
    tags: [{id: 1, size: 0.04}]
