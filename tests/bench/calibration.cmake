# Intrinsic calibration from 20 rendered views of a 6x8 tag board: vbc (ViSP's VVS calibration
# with parameter standard deviations) against OpenCV's calibrateCamera on the same points.
vbc_add_benchmark(calibration LIBS vbc::perception visp_robot opencv_calib3d)
target_include_directories(bench_calibration PRIVATE ${PROJECT_SOURCE_DIR}/tests)
