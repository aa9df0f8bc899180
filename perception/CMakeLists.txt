# vbc_perception: AprilTag detection (system libapriltag), ViSP pose, scene estimation,
# tracking. Must not use policy, control or sim.
vbc_add_component(perception
  SOURCES
    src/tag_family.cpp
  PUBLIC_DEPS visp_core visp_vision visp_klt visp_mbt opencv_core
  PRIVATE_DEPS apriltag::apriltag)
