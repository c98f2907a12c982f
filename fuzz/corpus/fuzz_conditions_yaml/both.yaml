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
conditions:
  - name: rot10_y
    rotation_deg: [0, 10, 0]
    translation_frac: [0, 0, 0]
    trials: 5
  - name: trans30_x
    translation_frac: [0.3, 0, 0]
