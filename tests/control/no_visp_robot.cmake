# Fails if a binary that links only vbc::control pulls in ViSP's robot module (simulators):
# control owns no plant (DESIGN.md). Run as: cmake -DBINARY=<file> -P no_visp_robot.cmake
execute_process(COMMAND ldd ${BINARY} OUTPUT_VARIABLE deps RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ldd ${BINARY} failed (${rc})")
endif()
if(deps MATCHES "libvisp_robot")
  message(FATAL_ERROR "vbc_control links visp_robot:\n${deps}")
endif()
if(NOT deps MATCHES "libvisp_vs")
  message(FATAL_ERROR "unexpected: ${BINARY} does not link libvisp_vs, the check proves nothing")
endif()
