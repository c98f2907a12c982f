base: &b {shape: box, size: [0.1, 0.1, 0.1], mass: 0.2}
objects:
  - {<<: *b, name: anchored}
