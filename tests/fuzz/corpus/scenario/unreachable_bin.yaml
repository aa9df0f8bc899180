# The bin is 0.85 m from the arm base: beyond the 0.685 m reach.
arm: {urdf: ../../arm/vbc_arm.urdf}
table: {size: [2.0, 1.2], center: [0.5, 0.0]}
cameras:
  - {name: scene, px: 500, pose: {eye: [1.0, 0, 0.7], target: [0.3, 0, 0]}}
objects:
  - {name: box1, class: box, shape: box, size: [0.04, 0.04, 0.04], pose: [0.40, 0.00, 0.0]}
bins:
  - {name: far_bin, classes: [box], pose: [0.85, 0.0, 0]}
