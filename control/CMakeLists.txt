# vbc_control: visual servoing and the pick-and-place skill. Owns no plant: measurements,
# Jacobians and joint states come in, commands go out. Must not use sim, Simbody,
# visp_robot, perception or policy.
vbc_add_component(control
  SOURCES
    src/command_limits.cpp
    src/damped_inverse.cpp
    src/desired_pose.cpp
    src/joint_homing.cpp
    src/phase.cpp
    src/pick_place_skill.cpp
    src/servo_config.cpp
    src/skill_config.cpp
    src/straight_move.cpp
    src/visual_servo.cpp
  PUBLIC_DEPS visp_core visp_visual_features visp_vs Eigen3::Eigen)
