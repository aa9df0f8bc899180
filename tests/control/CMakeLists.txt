vbc_add_gtest(control phase LIBS vbc::control LABELS unit)
vbc_add_gtest(control servo_config LIBS vbc::control LABELS unit)
vbc_add_gtest(control command_limits LIBS vbc::control LABELS unit)
vbc_add_gtest(control damped_inverse LIBS vbc::control LABELS unit)
vbc_add_gtest(control joint_homing LIBS vbc::control LABELS unit)
# visp_robot (vpSimulatorCamera) in the tests only: the control target must not link it.
vbc_add_gtest(control visual_servo LIBS vbc::control visp_robot LABELS unit)
vbc_add_gtest(control visual_servo_arm LIBS vbc::control visp_robot LABELS unit)
vbc_add_gtest(control pick_place_skill LIBS vbc::control LABELS unit)
# The skill test links vbc::control alone: its shared-library closure must not hold visp_robot.
add_test(NAME control.no_visp_robot
         COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:test_control_pick_place_skill>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/control/no_visp_robot.cmake)
set_tests_properties(control.no_visp_robot PROPERTIES LABELS "control;unit")
vbc_add_gtest(control pick_place_skill_arm LIBS vbc::control LABELS unit)
