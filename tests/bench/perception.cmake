# Tag detection + pose: vbc against raw libapriltag and ViSP's vpDetectorAprilTag on the same
# 640x480 frames with the same settings (BENCHMARKS.md "## perception").
vbc_add_benchmark(perception LIBS vbc::perception visp_detection visp_io apriltag::apriltag)
