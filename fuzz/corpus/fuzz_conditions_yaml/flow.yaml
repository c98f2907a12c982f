{objects: [{name: a, shape: box, size: [0.1, 0.1, 0.1], mass: 0.2}], conditions: [{name: c, rotation_deg: [1, 2, 3], trials: 2}]}
