# The application, in four layers, each its own library target with its own include folder
# (app/<layer>/include/vbc/app/<layer>/). A layer links only the layers below it, so including
# a header of a layer above fails to compile (tests/edges proves it):
#
#   cli   -> video -> loop -> io -> components (perception, policy, control, sim, common)
#
#   io     the files users write and read: camera, scenario, registry, board, calibration
#          outputs, frame sources, annotated output
#   loop   the closed loop: policies (scripted, expert, learned), phase decision, servo driver,
#          the episode runner
#   video  recorded demonstrations: analysis, task extraction, replay, imitation
#   cli    one thin file per subcommand, progress bar, logging set-up, and main

# vbc_add_app_layer(NAME [PUBLIC_DEPS ...] [PRIVATE_DEPS ...]): sources are app/NAME/src/*.cpp.
function(vbc_add_app_layer name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/*.cpp)
  list(REMOVE_ITEM sources ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/main.cpp)
  add_library(vbc_app_${name} ${sources})
  add_library(vbc::app_${name} ALIAS vbc_app_${name})
  target_include_directories(vbc_app_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  target_link_libraries(vbc_app_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} vbc_warnings)
  set_target_properties(vbc_app_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  vbc_simbody_compatible(vbc_app_${name})
endfunction()

vbc_add_app_layer(io
  PUBLIC_DEPS vbc::perception vbc::policy vbc::control vbc::sim vbc::common
              yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog HDF5::HDF5
               JPEG::JPEG PNG::PNG TIFF::TIFF PkgConfig::WEBP PkgConfig::STB)
vbc_add_app_layer(loop
  PUBLIC_DEPS vbc::app_io
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json)
# Under mpirun, rank 0 gathers the ranks' reports with MPI (optional: without it, --shard and
# `vbc sim merge` do the same by hand).
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND)
  target_link_libraries(vbc_app_loop PRIVATE MPI::MPI_C)
  # The C API only: without these, <mpi.h> pulls in the deprecated C++ bindings and their library.
  target_compile_definitions(vbc_app_loop PRIVATE VBC_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  message(STATUS "MPI not found: vbc sim under mpirun will not merge at rank 0")
endif()

vbc_add_app_layer(video
  PUBLIC_DEPS vbc::app_loop
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_tracking)
vbc_add_app_layer(cli
  PUBLIC_DEPS vbc::app_video CLI11::CLI11
  PRIVATE_DEPS yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json)

add_executable(vbc cli/src/main.cpp)
target_link_libraries(vbc PRIVATE vbc::app_cli spdlog::spdlog vbc_warnings)
vbc_simbody_compatible(vbc)
set_target_properties(vbc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# vbc finds its assets at <prefix>/share/vbc/assets beside <prefix>/bin/vbc (app/io/assets.hpp):
# in the build tree that is a link to the sources' assets.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/vbc)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/assets ${PROJECT_BINARY_DIR}/share/vbc/assets SYMBOLIC)
