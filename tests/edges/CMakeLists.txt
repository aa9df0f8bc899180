# The component edges of DESIGN.md, checked by the compiler: each probe is one source file
# including one header, compiled with exactly the usage requirements of one component. A
# forbidden include must fail to compile; an allowed one (the control case) must compile.

# vbc_edge_probe(NAME LINKS_COMPONENT INCLUDES_HEADER EXPECT pass|fail)
function(vbc_edge_probe name component header expect)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/edge_${name}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint vbc_edge_probe_${name}() { return 0; }\n")
  add_library(edge_${name} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(edge_${name} PRIVATE vbc::${component})
  add_test(NAME edges.${name}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target edge_${name})
  set_tests_properties(edges.${name} PROPERTIES LABELS "edges" RUN_SERIAL TRUE)
  if(expect STREQUAL "fail")
    set_tests_properties(edges.${name} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

vbc_edge_probe(app_sees_perception     app     vbc/perception/tag_family.hpp pass)
vbc_edge_probe(app_sees_control        app     vbc/control/phase.hpp          pass)
vbc_edge_probe(control_not_perception  control vbc/perception/tag_family.hpp fail)
vbc_edge_probe(perception_not_control  perception vbc/control/phase.hpp       fail)
vbc_edge_probe(app_sees_sim            app     vbc/sim/arm_interface.hpp      pass)
vbc_edge_probe(app_sees_policy         app     vbc/policy/phase_filter.hpp    pass)
vbc_edge_probe(control_not_sim         control vbc/sim/arm_interface.hpp      fail)
vbc_edge_probe(control_not_policy      control vbc/policy/phase_filter.hpp    fail)
vbc_edge_probe(policy_not_control      policy  vbc/control/phase.hpp          fail)
vbc_edge_probe(policy_not_perception   policy  vbc/perception/tag_family.hpp  fail)
vbc_edge_probe(sim_not_perception      sim     vbc/perception/tag_family.hpp  fail)
vbc_edge_probe(sim_not_control         sim     vbc/control/phase.hpp          fail)
vbc_edge_probe(perception_not_sim      perception vbc/sim/arm_interface.hpp   fail)
