# A typo: "colour" is not a field of an object (it is "color").
arm: {urdf: ../../arm/vbc_arm.urdf}
cameras:
  - {name: scene, px: 500, pose: {eye: [1.0, 0, 0.7], target: [0.3, 0, 0]}}
objects:
  - {name: box1, class: box, shape: box, size: [0.04, 0.04, 0.04], pose: [0.4, 0.0, 0.0],
     colour: [1, 0, 0]}
bins:
  - {name: bin, classes: [box], pose: [0.12, -0.4, 0]}
