vbc_add_gtest(control phase LIBS vbc::control LABELS unit)
vbc_add_gtest(control servo_config LIBS vbc::control LABELS unit)
vbc_add_gtest(control command_limits LIBS vbc::control LABELS unit)
vbc_add_gtest(control damped_inverse LIBS vbc::control LABELS unit)
# visp_robot (vpSimulatorCamera) in the tests only: the control target must not link it.
vbc_add_gtest(control visual_servo LIBS vbc::control visp_robot LABELS unit)
vbc_add_gtest(control visual_servo_arm LIBS vbc::control visp_robot LABELS unit)
vbc_add_gtest(control pick_place_skill LIBS vbc::control LABELS unit)
