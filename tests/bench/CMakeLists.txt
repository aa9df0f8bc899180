# Google Benchmark programs: each compares vbc side by side with the reference it is
# measured against, in one run. Built with the tests, run by hand (see BENCHMARKS.md).
find_package(benchmark REQUIRED)

# vbc_add_benchmark(NAME LIBS ... [SIMBODY])
function(vbc_add_benchmark name)
  cmake_parse_arguments(ARG "SIMBODY" "" "LIBS" ${ARGN})
  add_executable(bench_${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_bench.cpp)
  target_link_libraries(bench_${name} PRIVATE ${ARG_LIBS} benchmark::benchmark vbc_warnings)
  target_compile_definitions(bench_${name} PRIVATE
    VBC_TESTDATA_DIR="${PROJECT_SOURCE_DIR}/assets/testdata"
    VBC_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
    VBC_VISP_IMAGES_DIR="${VBC_VISP_IMAGES_DIR}")
  if(ARG_SIMBODY)
    vbc_simbody_compatible(bench_${name})
  endif()
  set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endfunction()

file(GLOB VBC_BENCH_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(list ${VBC_BENCH_LISTS})
  include(${list})
endforeach()
