# vbc_app: the composition root (config loading, pipelines, CLI subcommands) and the `vbc`
# executable. Each subcommand lives in its own src/cmd_<name>.cpp.
file(GLOB VBC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM VBC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)

vbc_add_component(app
  SOURCES ${VBC_APP_SOURCES}
  PUBLIC_DEPS vbc::perception vbc::policy vbc::control vbc::sim
              yaml-cpp CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
vbc_simbody_compatible(vbc_app)
target_compile_definitions(vbc_app PUBLIC VBC_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

add_executable(vbc src/main.cpp)
target_link_libraries(vbc PRIVATE vbc::app vbc_warnings)
vbc_simbody_compatible(vbc)
set_target_properties(vbc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
