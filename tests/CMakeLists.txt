# GoogleTest through CTest. One <component>/<unit>_test.cpp per unit, labelled by component.
find_package(GTest REQUIRED)
include(GoogleTest)

# `cmake --build B --target vbc_unit_tests`: only the executables of unit-labelled tests (what
# the sanitizer pass of scripts/test.sh runs).
add_custom_target(vbc_unit_tests)

# vbc_add_gtest(COMPONENT UNIT LIBS ... [LABELS ...] [SIMBODY] [TIMEOUT s])
# Builds tests/<COMPONENT>/<UNIT>_test.cpp into test_<COMPONENT>_<UNIT> and registers each
# test case with the labels "<COMPONENT>" plus LABELS (e.g. slow, integration).
function(vbc_add_gtest component unit)
  cmake_parse_arguments(ARG "SIMBODY" "TIMEOUT" "LIBS;LABELS" ${ARGN})
  set(target test_${component}_${unit})
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${component}/${unit}_test.cpp)
  if(NOT EXISTS ${source})
    # Several people edit the tree at once; a test listed before its file exists is skipped
    # with a warning locally, and fails the configure in CI.
    if(DEFINED ENV{CI})
      message(FATAL_ERROR "test source ${source} is missing")
    endif()
    message(WARNING "skipping test ${target}: ${source} does not exist yet")
    return()
  endif()
  add_executable(${target} ${source})
  if("unit" IN_LIST ARG_LABELS)
    add_dependencies(vbc_unit_tests ${target})
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main vbc_warnings)
  target_compile_definitions(${target} PRIVATE
    VBC_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/assets/testdata"
    VBC_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
    VBC_VISP_IMAGES_DIR="${VBC_VISP_IMAGES_DIR}"
    VBC_BINARY="$<TARGET_FILE:vbc>")
  if(ARG_SIMBODY)
    vbc_simbody_compatible(${target})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${target}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  # gtest_discover_tests flattens a LABELS list into separate properties, so the labels are set
  # by a script that CTest runs after the discovered tests are defined.
  set(labels ${component} ${ARG_LABELS})
  set(label_script ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${label_script}
    "foreach(test_name IN LISTS ${target}_TESTS)\n"
    "  set_tests_properties(\"\${test_name}\" PROPERTIES LABELS \"${labels}\")\n"
    "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_script})
endfunction()

add_subdirectory(edges)
foreach(component perception policy control sim app e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt)
  endif()
endforeach()

if(VBC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# Docs that travel with the repo (label "docs"): every relative Markdown link resolves inside
# the clone, and the --help blocks of docs/cli/*.md are those of the built vbc.
add_test(NAME docs.links
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/tests/docs/links.cmake)
add_test(NAME docs.cli_pages
  COMMAND ${CMAKE_COMMAND} -DVBC=$<TARGET_FILE:vbc> -DROOT=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/tests/docs/cli_pages.cmake)
set_tests_properties(docs.links docs.cli_pages PROPERTIES LABELS docs TIMEOUT 60)

# cmake --install to a scratch prefix, a project outside vbc built against find_package(vbc),
# and the installed vbc running on the assets under its prefix (label "install").
add_test(NAME install.consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
          -DWORK=${PROJECT_BINARY_DIR}/install-test -P ${PROJECT_SOURCE_DIR}/tests/install/install_test.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS "install;integration" TIMEOUT 600 RUN_SERIAL TRUE)
# cpack -G DEB: the two Debian packages, their dependencies and files, the unpacked vbc running.
add_test(NAME install.debian_package
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DWORK=${PROJECT_BINARY_DIR}/package-test
          -P ${PROJECT_SOURCE_DIR}/tests/install/package_test.cmake)
set_tests_properties(install.debian_package PROPERTIES LABELS "install;integration" TIMEOUT 600 RUN_SERIAL TRUE)
