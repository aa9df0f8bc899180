# vbc_sim: the Simbody arm and scene and the offscreen EGL renderer. Simbody, urdfdom,
# EGL/OpenGL and libapriltag stay private: no type of theirs appears in include/.
# Must not use perception, policy or control.
vbc_add_component(sim
  SOURCES
    src/arm_interface.cpp
    src/frame_on_demand.cpp
    src/pixel_noise.cpp
    src/renderer.cpp
    src/sim_config.cpp
    src/tag_texture.cpp
    src/urdf_loader.cpp
    src/world.cpp
  PUBLIC_DEPS visp_core opencv_core
  PRIVATE_DEPS SimTKsimbody SimTKmath SimTKcommon ${urdfdom_LIBRARIES} OpenGL::OpenGL
               OpenGL::EGL apriltag::apriltag)
target_include_directories(vbc_sim SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
vbc_simbody_compatible(vbc_sim)
