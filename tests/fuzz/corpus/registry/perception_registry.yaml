# Example scene registry for AprilTag.pgm (12 tags, 36h11, 0.053 m, on one printed sheet):
# tag 12 is the world reference, two "objects" and a "bin" are single tags on the sheet.
world:
  tag: {family: 36h11, id: 12, size: 0.053}
objects:
  - name: tag8_object
    class: marker
    tags:
      - {family: 36h11, id: 8, size: 0.053}
  - name: tag19_object
    class: marker
    tags:
      - {family: 36h11, id: 19, size: 0.053}
bins:
  - name: tag15_bin
    accepts: marker
    tags:
      - {id: 15, size: 0.053}
