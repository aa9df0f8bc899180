# sort3_variant: sort3 with what the default model never saw in training: the box and the can
# swap sides of the table, every object has another colour (orange box, purple can, teal pen)
# and the pen lies further out at a wider yaw; the light comes from the other side. Same arm,
# cameras, tags and bins, so a model trained on sort3 applies (BENCHMARKS.md: evaluated on
# seeds 0.., beside the expert). Fields as documented in sort3.yaml.
name: sort3_variant

arm:
  urdf: ../arm/vbc_arm.urdf
  base_pose: [0, 0, 0, 0, 0, 0]        # x y z roll pitch yaw of the base in the world
  q_initial: [0, 0, 1.3, 0.27, -1.5708, 0]   # flange down, TCP ~0.32 m above the table

table:                                  # world z = 0 is the table top
  size: [1.2, 1.0]
  center: [0.3, 0.0]
  thickness: 0.04
  color: [0.72, 0.66, 0.55]
  reference_tag: {family: tag36h11, id: 100, size: 0.06, pose: [0.62, -0.32, 0.0]}  # x y yaw

cameras:
  - name: scene                         # fixed camera opposite the arm, looking back at it
    mount: fixed
    width: 640
    height: 480
    px: 560
    py: 560
    u0: 319.5
    v0: 239.5
    pose: {eye: [1.05, 0.0, 0.75], target: [0.3, 0.0, 0.0]}
  - name: wrist                         # on the flange: its pose is the URDF's e_M_c
    mount: wrist
    width: 320
    height: 240
    px: 280
    py: 280

objects:                                # pose: [x, y, yaw], or region: {x, y, yaw} ranges
  - name: red_box
    class: box
    shape: box
    size: [0.04, 0.04, 0.04]            # box: x y z extents
    mass: 0.10
    friction: 0.6
    color: [0.90, 0.50, 0.15]
    tag: {family: tag36h11, id: 1, size: 0.03}
    region: {x: [0.30, 0.44], y: [-0.04, 0.08], yaw: [-3.1416, 3.1416]}
  - name: blue_can
    class: cylinder
    shape: cylinder
    size: [0.05, 0.07]                  # cylinder: diameter, height
    mass: 0.12
    color: [0.50, 0.30, 0.75]
    tag: {family: tag36h11, id: 2, size: 0.03}
    region: {x: [0.30, 0.44], y: [-0.20, -0.08], yaw: [-3.1416, 3.1416]}
  - name: green_pen
    class: pen
    shape: pen
    size: [0.12, 0.034]                 # pen (a marker): length, diameter (lies along its x)
    mass: 0.03
    color: [0.15, 0.55, 0.55]
    tag: {family: tag36h11, id: 3, size: 0.03}   # smaller is not decoded by the scene camera
    region: {x: [0.38, 0.48], y: [0.14, 0.22], yaw: [-1.0, 1.0]}

bins:                                   # pose: [x, y, yaw] of the bin centre
  - name: solids_bin
    classes: [box, cylinder]
    pose: [0.12, -0.38, 0.0]
    inner_size: [0.16, 0.16]
    wall_height: 0.04
    wall_thickness: 0.008
    color: [0.25, 0.45, 0.30]
    tag: {family: tag36h11, id: 10, size: 0.04}
  - name: pens_bin
    classes: [pen]
    pose: [0.12, 0.38, 0.0]
    inner_size: [0.16, 0.16]
    color: [0.30, 0.30, 0.50]
    tag: {family: tag36h11, id: 11, size: 0.04}

randomisation:                          # drawn per episode from its seed
  positions: true                       # objects uniformly in their regions, no overlap
  color_jitter: 0.08                    # +- per colour channel
  lighting: true                        # light direction and levels
  table_texture: true                   # seeded noise texture on the table
  image_noise: 2.0                      # Gaussian pixel noise, grey levels
  # tag_ids: [20, 60]                   # draw object tag ids from this range (off here)

lighting:                               # renderer defaults (randomisation may override)
  direction: [0.3, 0.25, -1.0]
  ambient: 0.4
  diffuse: 0.6
  background: [0.80, 0.84, 0.90]
  samples: 1                            # MSAA samples; 4 looks better, costs 2.3x on llvmpipe

physics:
  integrator_accuracy: 1.0e-4           # Runge-Kutta-Merson
  contact_stiffness: 1.0e6
  contact_dissipation: 1.0
  sleep_resting_objects: true          # lock resting objects (exact: nothing but the grasp moves them)
  sleep_wake_distance: 0               # no waking by the TCP: only the grasp moves them

time_limit: 60                          # simulated seconds per episode
control_rate: 30                        # policy ticks per second (the camera rate)
success:
  margin: 0.0                           # object centre inside the bin walls by this much
  max_speed: 0.02                       # object at rest
  arm_clearance: 0.05                   # TCP above the bin walls by this much at the end
  settle_time: 0.5
