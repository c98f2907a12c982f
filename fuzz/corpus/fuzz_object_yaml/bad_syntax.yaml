objects: [ {name: x, size: [0.1,
  - ]
&a *b !!x
