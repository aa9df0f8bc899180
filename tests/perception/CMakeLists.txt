vbc_add_gtest(perception tag_family LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception region_tag_detector LIBS vbc::perception visp_io visp_robot apriltag::apriltag
              LABELS unit)
vbc_add_gtest(perception tag_detector LIBS vbc::perception visp_io visp_robot apriltag::apriltag
              LABELS unit)
vbc_add_gtest(perception intrinsic_calibration LIBS vbc::perception visp_robot visp_io opencv_calib3d LABELS unit)
vbc_add_gtest(perception hand_eye_calibration LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception tag_bundle_calibration LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception extrinsic_calibration LIBS vbc::perception visp_robot LABELS unit)
vbc_add_gtest(perception pose_statistics LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception tag_pose LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception calibration_board LIBS vbc::perception visp_robot LABELS unit)
vbc_add_gtest(perception tag_tracker LIBS vbc::perception visp_robot apriltag::apriltag opencv_imgproc
              LABELS unit)
vbc_add_gtest(perception scene_estimator LIBS vbc::perception LABELS unit)
