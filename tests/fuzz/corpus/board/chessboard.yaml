type: chessboard
rows: 6
cols: 9
square: 0.025
pitch: 0.025
dpi: 300
