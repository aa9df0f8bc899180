# libFuzzer targets, one per file format a user hands to vbc (docs/fuzzing.md). Built only with
# VBC_FUZZ (preset "fuzz"); `cmake --build --preset fuzz` builds target vbc_fuzzers, i.e. these
# executables and the vbc libraries they link, nothing else.
#
# Each target <name>_fuzz.cpp drives the vbc loader the CLI calls on that format. CTest runs it
# once over its seed corpus (corpus/<name>/, rebuilt by make_corpus.sh from assets/) and over the
# inputs of every crash found so far (regressions/<name>/): test fuzz.<name>.replay.

add_custom_target(vbc_fuzzers)

# The fuzz build compiles, of each vbc library, only the sources the targets link (27 of their
# 75: a fresh build took 800 s with all of them and 312 s with 26 of them, on the shared 2-core VM),
# since the fuzz stage of scripts/test.sh has a time budget. The libraries keep their flags,
# include folders and links. A target that comes to need another source fails to link, naming
# the missing symbol: add its file here. The executables link with lld (preset), 6x faster than
# ld.bfd on these.
# (control contributes nothing but is linked by app_io; one small file keeps it a library.)
function(vbc_fuzz_keep_sources target)
  get_target_property(dir ${target} SOURCE_DIR)
  list(TRANSFORM ARGN PREPEND ${dir}/)
  set_property(TARGET ${target} PROPERTY SOURCES ${ARGN})
endfunction()
vbc_fuzz_keep_sources(vbc_common src/atomic_file.cpp src/silence_stdout.cpp)
vbc_fuzz_keep_sources(vbc_perception src/apriltag_family_table.cpp src/calibration_board.cpp
  src/corner_refinement.cpp src/scene_registry.cpp src/tag_detector.cpp src/tag_family.cpp)
vbc_fuzz_keep_sources(vbc_policy src/cifar10.cpp src/dataset_info.cpp src/frames_csv.cpp
  src/model_info.cpp src/policy_config.cpp)
vbc_fuzz_keep_sources(vbc_control src/phase.cpp)
vbc_fuzz_keep_sources(vbc_sim src/frame_on_demand.cpp src/pixel_noise.cpp src/renderer.cpp
  src/sim_config.cpp src/tag_texture.cpp src/urdf_loader.cpp)
vbc_fuzz_keep_sources(vbc_app_io io/src/board_file.cpp io/src/camera_file.cpp
  io/src/frame_source.cpp io/src/image_header.cpp io/src/pose_yaml.cpp io/src/registry_file.cpp
  io/src/scenario_file.cpp)

# Shared by all targets: scratch files in /dev/shm, quiet OpenCV and spdlog.
add_library(vbc_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(vbc_fuzz_support PUBLIC opencv_core spdlog::spdlog PRIVATE vbc_warnings)

# vbc_add_fuzzer(NAME LIBS ... [SIMBODY]): tests/fuzz/NAME_fuzz.cpp -> fuzz_NAME (in bin/fuzz/).
function(vbc_add_fuzzer name)
  cmake_parse_arguments(ARG "SIMBODY" "" "LIBS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${name}_fuzz.cpp)
  target_link_libraries(${target} PRIVATE vbc_fuzz_support ${ARG_LIBS} vbc_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE VBC_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
  if(ARG_SIMBODY)
    vbc_simbody_compatible(${target})
  endif()
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/fuzz)
  add_dependencies(vbc_fuzzers ${target})

  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(dirs ${corpus})
  if(IS_DIRECTORY ${regressions})
    list(APPEND dirs ${regressions})
  endif()
  # -runs=0: execute every file once and stop; a crash exits 77 (or aborts), a clean pass 0.
  add_test(NAME fuzz.${name}.replay COMMAND ${target} -runs=0 ${dirs})
  # OpenCV's bound on an image's pixels set to vbc's, as scripts/fuzz.sh does.
  set_tests_properties(fuzz.${name}.replay PROPERTIES LABELS "fuzz" TIMEOUT 300
    ENVIRONMENT "OPENCV_IO_MAX_IMAGE_PIXELS=67108864")
endfunction()

vbc_add_fuzzer(scenario LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(registry LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(board LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(camera_xml LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(camera_yaml LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(frames_csv LIBS vbc::policy)
vbc_add_fuzzer(dataset_json LIBS vbc::policy)
vbc_add_fuzzer(episode_json LIBS vbc::policy)
vbc_add_fuzzer(model_json LIBS vbc::policy)
vbc_add_fuzzer(cifar10 LIBS vbc::policy)
vbc_add_fuzzer(urdf LIBS vbc::sim SimTKsimbody SimTKmath SimTKcommon SIMBODY)
target_include_directories(fuzz_urdf PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
vbc_add_fuzzer(image LIBS vbc::app_io SIMBODY)
vbc_add_fuzzer(video LIBS vbc::app_io SIMBODY)
