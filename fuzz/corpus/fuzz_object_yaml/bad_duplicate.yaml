objects:
  - {name: box1, shape: box, size: [0.1, 0.1, 0.1], mass: 0.1}
conditions:
  - {name: optimal, translation_frac: [0, 0, 0]}
  - {name: q, name: r, translation_frac: [0, 0, 0]}
