cmake_minimum_required(VERSION 3.25)
project(vbc VERSION 0.1.0 DESCRIPTION "Visual behaviour cloning for robot pick-and-place" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VBC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VBC_BUILD_BENCHMARKS "Build the Google Benchmark programs in tests/bench" ON)
# AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer on every target, the
# executables and the training module included, so the runtime loads first. Preset "asan"
# (CMakePresets.json); the suppressions and options are in tests/sanitizers/.
option(VBC_SANITIZE "Build everything with ASan + LSan + UBSan" OFF)
# UBSan's nonnull-attribute check is off: ViSP 3.5's inline vpArray2D copy constructor
# (vpArray2D.h:165) calls memcpy(nullptr, nullptr, 0) for every empty vpColVector copied, in
# vbc's translation units, and recovery is off, so it would stop every servo test.
if(VBC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=nonnull-attribute -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (tests/fuzz/, docs/fuzzing.md), clang only. Preset "fuzz" turns it on
# together with VBC_SANITIZE and off the tests and benchmarks. Every vbc library gets
# libFuzzer's coverage instrumentation without its main(); only the fuzz executables link
# -fsanitize=fuzzer.
option(VBC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(VBC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VBC_FUZZ needs clang (GCC has no libFuzzer): cmake --preset fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VbcDependencies)
include(VbcTargets)

add_subdirectory(common)
add_subdirectory(perception)
add_subdirectory(policy)
add_subdirectory(control)
add_subdirectory(sim)
add_subdirectory(app)
include(VbcInstall)
include(VbcPackage)

if(VBC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VBC_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
