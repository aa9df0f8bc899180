# heldout_layout: held out from training (family_train): four objects (training draws
# at most three), so one class comes twice; the bins swap sides (solids on the left, pens on
# the right) and are larger; the objects lie further out; the scene camera moves 1.5 times
# as far as in training; object tags 60-99.
name: heldout_layout

arm:
  urdf: ../arm/vbc_arm.urdf            # relative to this file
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

objects:                                # templates: each episode draws its objects from these
  - name: box
    class: box
    shape: box
    size: [0.04, 0.04, 0.04]
    mass: 0.10
    friction: 0.6
    tag: {family: tag36h11, id: 1, size: 0.03}
    region: {x: [0.30, 0.30], y: [-0.15, -0.15], yaw: [-3.1416, 3.1416]}   # yaw range used
  - name: can
    class: cylinder
    shape: cylinder
    size: [0.05, 0.07]
    mass: 0.12
    tag: {family: tag36h11, id: 2, size: 0.03}
    region: {x: [0.30, 0.30], y: [0.0, 0.0], yaw: [-3.1416, 3.1416]}
  - name: pen
    class: pen
    shape: pen
    size: [0.12, 0.034]
    mass: 0.03
    tag: {family: tag36h11, id: 3, size: 0.03}
    region: {x: [0.40, 0.40], y: [0.17, 0.17], yaw: [-0.8, 0.8]}

bins:
  - name: solids_bin
    classes: [box, cylinder]
    pose: [0.12, 0.38, 0.0]
    inner_size: [0.18, 0.18]
    wall_height: 0.04
    wall_thickness: 0.008
    color: [0.25, 0.45, 0.30]
    tag: {family: tag36h11, id: 10, size: 0.04}
  - name: pens_bin
    classes: [pen]
    pose: [0.12, -0.38, 0.0]
    inner_size: [0.18, 0.18]
    color: [0.30, 0.30, 0.50]
    tag: {family: tag36h11, id: 11, size: 0.04}

randomisation:
  objects: {count: [4, 4], region: {x: [0.31, 0.50], y: [-0.21, 0.21]}, size_scale: [0.9, 1.1]}
  tag_ids: [60, 99]
  colors: {hue: [[0, 90], [150, 270], [330, 360]], saturation: [0.35, 1.0], value: [0.35, 1.0]}
  distractors: {count: [0, 1], shapes: [box, cylinder], size: [0.02, 0.045]}
  bins: {shift: 0.015, turn: 0.08}
  camera: {shift: 0.0225, turn: 0.03}
  positions: true
  lighting: true
  table_texture: true
  image_noise: 2.0

lighting:                               # renderer defaults (randomisation may override)
  direction: [-0.3, -0.2, -1.0]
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

time_limit: 80                          # simulated seconds per episode
control_rate: 30                        # policy ticks per second (the camera rate)
success:
  margin: 0.0                           # object centre inside the bin walls by this much
  max_speed: 0.02                       # object at rest
  arm_clearance: 0.05                   # TCP above the bin walls by this much at the end
  settle_time: 0.5
