# Helpers shared by the component CMakeLists.

# Warnings for vbc's own code only; third-party headers come in as SYSTEM includes.
include(GNUInstallDirs)

add_library(vbc_warnings INTERFACE)
target_compile_options(vbc_warnings INTERFACE $<BUILD_INTERFACE:-Wall -Wextra>)
# Linked privately by the static libraries, so it travels in their export (empty once installed).
install(TARGETS vbc_warnings EXPORT vbcTargets COMPONENT development)

# Debian's Simbody 3.7 was built without NDEBUG and StateImpl's layout depends on it:
# any translation unit that includes Simbody must be compiled with -UNDEBUG
# (notes/simbody.md section 1).
function(vbc_simbody_compatible target)
  target_compile_options(${target} PRIVATE -UNDEBUG)
endfunction()

# vbc_add_component(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library per component: its public headers under <folder>/include/vbc/<folder>/, the
# repository root never an include directory, so a header of a component that is not linked
# cannot be found (the edges of DESIGN.md, enforced by the compiler).
function(vbc_add_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(vbc_${name} ${ARG_SOURCES})
  add_library(vbc::${name} ALIAS vbc_${name})
  target_include_directories(vbc_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(vbc_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS} vbc_warnings)
  set_target_properties(vbc_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  # Installed with its public headers; exported as vbc::<name> (cmake/VbcInstall.cmake).
  install(TARGETS vbc_${name} EXPORT vbcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development)
endfunction()
