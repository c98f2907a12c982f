objects:
  - name: tall_can
    shape: cylinder
    size: [0.066, 0.12]
    mass: 0.35
    friction: 0.7
    note: "330 ml can"
  - name: tea_box
    shape: box
    size: [0.150, 0.065, 0.075]
    mass: 0.12
