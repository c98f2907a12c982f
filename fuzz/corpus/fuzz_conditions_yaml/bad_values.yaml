objects:
  - name: x
    shape: sphere
    size: [.nan, -1]
    mass: 1e999
conditions:
  - name: box1
    rotation_deg: [0, 100, 0]
    trials: 1.5
