# Two boxes 2 cm apart: their footprints overlap.
arm: {urdf: ../../arm/vbc_arm.urdf}
cameras:
  - {name: scene, px: 500, pose: {eye: [1.0, 0, 0.7], target: [0.3, 0, 0]}}
objects:
  - {name: box1, class: box, shape: box, size: [0.04, 0.04, 0.04], pose: [0.40, 0.00, 0.0]}
  - {name: box2, class: box, shape: box, size: [0.04, 0.04, 0.04], pose: [0.40, 0.02, 0.0]}
bins:
  - {name: bin, classes: [box], pose: [0.12, -0.4, 0]}
