# vbc_perception: AprilTag detection (system libapriltag), ViSP pose, scene estimation,
# tracking. Must not use policy, control or sim.
vbc_add_component(perception
  SOURCES
    src/apriltag_family_table.cpp
    src/corner_refinement.cpp
    src/scene_estimator.cpp
    src/scene_registry.cpp
    src/region_tag_detector.cpp
    src/tag_detector.cpp
    src/tag_family.cpp
    src/tag_pose.cpp
    src/tag_tracker.cpp
  PUBLIC_DEPS visp_core visp_vision visp_klt visp_mbt opencv_core
  PRIVATE_DEPS vbc::common apriltag::apriltag opencv_calib3d opencv_imgproc)

# Offline calibration: boards, intrinsics, extrinsics, hand-eye, tag bundles.
target_sources(vbc_perception PRIVATE
  src/calibration_board.cpp
  src/extrinsic_calibration.cpp
  src/hand_eye_calibration.cpp
  src/intrinsic_calibration.cpp
  src/pose_statistics.cpp
  src/tag_bundle_calibration.cpp)
target_link_libraries(vbc_perception PRIVATE opencv_imgproc Eigen3::Eigen)
