# vbc_perception: AprilTag detection (system libapriltag), ViSP pose, scene estimation,
# tracking. Must not use policy, control or sim.
vbc_add_component(perception
  SOURCES
    src/apriltag_family_table.cpp
    src/tag_detector.cpp
    src/tag_family.cpp
    src/tag_pose.cpp
  PUBLIC_DEPS visp_core visp_vision visp_klt visp_mbt opencv_core
  PRIVATE_DEPS apriltag::apriltag opencv_calib3d)
