conditions:
  - name: rot10_y
    rotation_deg: [0, 10, 0]
    translation_frac: [0, 0, 0]
    trials: 5
  - name: trans30_x
    translation_frac: [0.3, 0, 0]
