type: circles
rows: 4
cols: 5
spacing: 0.02
pitch: 0.02
dpi: 300
