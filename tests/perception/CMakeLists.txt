vbc_add_gtest(perception tag_family LIBS vbc::perception LABELS unit)
vbc_add_gtest(perception intrinsic_calibration LIBS vbc::perception visp_robot visp_io opencv_calib3d LABELS unit)
