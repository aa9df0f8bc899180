# `cmake --install build --prefix P`: the vbc executable, the bundled assets under
# P/share/vbc/assets (where vbc looks for them, app/io/assets.hpp), the component libraries
# with their public headers, and a CMake package: another project writes
#   find_package(vbc REQUIRED)
#   target_link_libraries(my_robot PRIVATE vbc::control vbc::perception)
# Two install components, which are also the two Debian packages (cmake/VbcPackage.cmake):
# "runtime" (vbc, its training module, the assets) and "development" (libraries, headers,
# the CMake package).
include(CMakePackageConfigHelpers)

install(TARGETS vbc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vbc/assets
        COMPONENT runtime PATTERN testdata EXCLUDE)

set(VBC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vbc)
install(EXPORT vbcTargets NAMESPACE vbc:: DESTINATION ${VBC_CMAKE_DIR} COMPONENT development)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/vbcConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/vbcConfig.cmake INSTALL_DESTINATION ${VBC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vbcConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vbcConfig.cmake ${PROJECT_BINARY_DIR}/vbcConfigVersion.cmake
        DESTINATION ${VBC_CMAKE_DIR} COMPONENT development)
