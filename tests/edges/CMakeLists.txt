# The component edges of DESIGN.md, checked by the compiler: each probe is one source file
# including one header, compiled with exactly the usage requirements of one component. A
# forbidden include must fail to compile; an allowed one (the control case) must compile.

# vbc_edge_probe(NAME LINKS_COMPONENT INCLUDES_HEADER EXPECT pass|fail)
function(vbc_edge_probe name component header expect)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/edge_${name}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint vbc_edge_probe_${name}() { return 0; }\n")
  add_library(edge_${name} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(edge_${name} PRIVATE vbc::${component})
  vbc_simbody_compatible(edge_${name})
  add_test(NAME edges.${name}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target edge_${name})
  set_tests_properties(edges.${name} PROPERTIES LABELS "edges" RUN_SERIAL TRUE)
  if(expect STREQUAL "fail")
    set_tests_properties(edges.${name} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

vbc_edge_probe(app_sees_perception     app_io  vbc/perception/tag_family.hpp pass)
vbc_edge_probe(app_sees_control        app_io  vbc/control/phase.hpp          pass)
vbc_edge_probe(control_not_perception  control vbc/perception/tag_family.hpp fail)
vbc_edge_probe(perception_not_control  perception vbc/control/phase.hpp       fail)
vbc_edge_probe(app_sees_sim            app_io  vbc/sim/arm_interface.hpp      pass)
vbc_edge_probe(app_sees_policy         app_io  vbc/policy/phase_filter.hpp    pass)
vbc_edge_probe(control_not_sim         control vbc/sim/arm_interface.hpp      fail)
vbc_edge_probe(control_not_policy      control vbc/policy/phase_filter.hpp    fail)
vbc_edge_probe(policy_not_control      policy  vbc/control/phase.hpp          fail)
vbc_edge_probe(policy_not_perception   policy  vbc/perception/tag_family.hpp  fail)
vbc_edge_probe(sim_not_perception      sim     vbc/perception/tag_family.hpp  fail)
vbc_edge_probe(sim_not_control         sim     vbc/control/phase.hpp          fail)
vbc_edge_probe(perception_not_sim      perception vbc/sim/arm_interface.hpp   fail)

# The common helpers: components use them privately, the app layers publicly; they use
# nothing of vbc.
vbc_edge_probe(io_sees_common          app_io  vbc/common/atomic_file.hpp     pass)
vbc_edge_probe(common_not_perception   common  vbc/perception/tag_family.hpp  fail)
vbc_edge_probe(common_not_app_io       common  vbc/app/io/scenario_file.hpp   fail)

# The app layers (app/CMakeLists.txt): cli -> video -> loop -> io -> components, and nothing
# runs back up. Each layer sees the one below; no layer sees one above.
vbc_edge_probe(loop_sees_io            app_loop  vbc/app/io/scenario_file.hpp      pass)
vbc_edge_probe(video_sees_loop         app_video vbc/app/loop/episode_runner.hpp   pass)
vbc_edge_probe(cli_sees_video          app_cli   vbc/app/video/replay.hpp          pass)
vbc_edge_probe(io_not_loop             app_io    vbc/app/loop/episode_runner.hpp   fail)
vbc_edge_probe(io_not_video            app_io    vbc/app/video/replay.hpp          fail)
vbc_edge_probe(io_not_cli              app_io    vbc/app/cli/progress.hpp          fail)
vbc_edge_probe(loop_not_video          app_loop  vbc/app/video/demo_analysis.hpp   fail)
vbc_edge_probe(loop_not_cli            app_loop  vbc/app/cli/commands.hpp          fail)
vbc_edge_probe(video_not_cli           app_video vbc/app/cli/progress.hpp          fail)
vbc_edge_probe(components_not_app      control   vbc/app/io/scenario_file.hpp      fail)

# Every include line of app/ and the components, checked against the layer order at once.
add_test(NAME edges.layer_includes
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/layer_includes.cmake)
set_tests_properties(edges.layer_includes PROPERTIES LABELS "edges")
