name: bad-shapes
shapes:
  body_size: [0.3, -0.3, 0.1]
