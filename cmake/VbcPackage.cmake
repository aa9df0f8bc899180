# `cpack -G DEB` in the build folder: two Debian packages for Debian 12,
#   vbc      the vbc command, its training module and the bundled assets (what a robot's
#            machine needs: `apt-get install ./vbc_<version>_amd64.deb`, then `vbc run`);
#   vbc-dev  the component libraries, their headers and the CMake package, for robot code
#            that embeds the servo or the tag pose (find_package(vbc)).
# Shared-library dependencies come from dpkg-shlibdeps; the rest are listed here.
set(CPACK_PACKAGE_NAME vbc)
set(CPACK_PACKAGE_VENDOR "vbc developers")
set(CPACK_PACKAGE_CONTACT "vbc developers <vbc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # <name>_<version>-<release>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME vbc)
# libglvnd loads Mesa's EGL driver at run time: no shared-library dependency names it.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri")
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "Visual behaviour cloning for robot pick-and-place: the vbc command, its LibTorch training
 module and the bundled arm, scenarios, demo and models.")

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME vbc-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
# What find_package(vbc) finds in turn (cmake/vbcConfig.cmake.in).
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS
    "cmake, libvisp-dev, libapriltag-dev, libopencv-dev, libeigen3-dev, libsimbody-dev, liburdfdom-dev, libegl-dev, libgl-dev, zlib1g-dev, nlohmann-json3-dev")
set(CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION
    "vbc's component libraries (perception, policy, control, sim, common) with their headers
 and CMake package: find_package(vbc), then link vbc::control, vbc::perception, ...")
set(CPACK_COMPONENT_DEVELOPMENT_DEPENDS runtime)

include(CPack)
