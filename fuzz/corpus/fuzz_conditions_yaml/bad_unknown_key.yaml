objects:
  - name: x
    shape: box
    size: [0.1, 0.1, 0.1]
    mass: 1
    colour: red
