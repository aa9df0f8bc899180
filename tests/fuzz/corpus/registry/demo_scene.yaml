world:
  tag:
    family: 36h11
    id: 100
    size: 0.06
  t_M_w: {t: [-0.62, 0.32, -0.0006], tu: [0, 0, 0]}
objects:
  - name: red_box
    class: box
    tags:
      - family: 36h11
        id: 1
        size: 0.03
        t_M_o: {t: [0, 0, -0.0205], tu: [0, 0, 0]}
  - name: blue_can
    class: cylinder
    tags:
      - family: 36h11
        id: 2
        size: 0.03
        t_M_o: {t: [0, 0, -0.0355], tu: [0, 0, 0]}
  - name: green_pen
    class: pen
    tags:
      - family: 36h11
        id: 3
        size: 0.03
        t_M_o: {t: [0, 0, -0.0175], tu: [0, 0, 0]}
bins:
  - name: solids_bin
    accepts: box,cylinder
    tags:
      - family: 36h11
        id: 10
        size: 0.04
        t_M_o: {t: [-0.146, 0, -0.0006], tu: [0, 0, 0]}
  - name: pens_bin
    accepts: pen
    tags:
      - family: 36h11
        id: 11
        size: 0.04
        t_M_o: {t: [-0.146, 0, -0.0006], tu: [0, 0, 0]}
