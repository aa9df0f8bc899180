# sim tests: the arm (URDF loader, kinematics, joint control), the world (contact, grasp),
# the renderer, bad input.
vbc_add_gtest(sim arm LIBS vbc::sim ${urdfdom_LIBRARIES} LABELS unit)
vbc_add_gtest(sim world LIBS vbc::sim LABELS unit)
vbc_add_gtest(sim renderer LIBS vbc::sim LABELS unit)
vbc_add_gtest(sim pixel_noise LIBS vbc::sim opencv_core LABELS unit)
vbc_add_gtest(sim frame_on_demand LIBS vbc::sim opencv_core LABELS unit)
vbc_add_gtest(sim rendered_tag LIBS vbc::sim vbc::perception LABELS integration)
vbc_add_gtest(sim bad_input LIBS vbc::app_io LABELS unit)
# One full sort3 episode: ~10 s of CPU, so slow (the 100-episode figure is in BENCHMARKS.md).
vbc_add_gtest(sim episode_runner LIBS vbc::app_loop LABELS integration slow)
