name: shelf
description: >-
  A shelf unit in front of a Panda-sized arm: two boards 0.35 m deep and a back panel
  0.75 m from the base, plus a round post beside it. Reaching to the back of the lower
  board means getting under the upper one.
spatial:
  - name: lower-board
    shape: { type: box, size: [0.35, 0.8, 0.03] }
    pose: { xyz: [0.575, 0.0, 0.30] }
  - name: upper-board
    shape: { type: box, size: [0.35, 0.8, 0.03] }
    pose: { xyz: [0.575, 0.0, 0.65] }
  - name: back-panel
    shape: { type: box, size: [0.03, 0.8, 0.9] }
    pose: { xyz: [0.765, 0.0, 0.45] }
  - name: post
    shape: { type: cylinder, radius: 0.04, length: 1.0 }
    pose: { xyz: [0.3, -0.55, 0.5] }
    margin: 0.01
