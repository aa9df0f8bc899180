# Physics peer (issue 13): vbc's Simbody World beside MuJoCo 2.2 on the same cell, in one run
# (BENCHMARKS.md "### physics peer"). Built only where Debian's libmujoco-dev is installed.
find_package(mujoco 2.2 QUIET)
if(mujoco_FOUND)
  # mujoco::mujoco lists /usr/include/libqhull_r/, which the package does not install: CMake
  # refuses a non-existent include path (notes/scale-out.md section 3).
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES /usr/include)
  vbc_add_benchmark(mujoco_peer LIBS vbc::app_io vbc::sim mujoco::mujoco ${urdfdom_LIBRARIES})
  target_sources(bench_mujoco_peer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_cell.cpp
                                           ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_mjcf.cpp)
  target_include_directories(bench_mujoco_peer SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
else()
  message(STATUS "bench_mujoco_peer skipped: MuJoCo 2.2 not found (Debian: libmujoco-dev)")
endif()
