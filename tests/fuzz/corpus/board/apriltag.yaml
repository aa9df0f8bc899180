# vbc calibration board (metres); board frame: origin at the first feature, x along a row, y up, z out of the board
type: apriltag
rows: 2
cols: 3
family: 36h11
first_id: 0
tag_size: 0.04
spacing: 0.01
ids:
  - [0, 1, 2]
  - [3, 4, 5]
pitch: 0.05
dpi: 300
