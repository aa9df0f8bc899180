# Builds the Debian packages with CPack into a scratch folder and checks what a lab would get:
# the runtime package's declared dependencies and files, the development package's files, and
# vbc running from the unpacked runtime package (it finds its assets and training module under
# the package's /usr, relocated here). scripts/test-deb.sh installs it on a clean Debian 12.
# Run as: cmake -DBUILD=<build dir> -DWORK=<scratch dir> -P package_test.cmake
foreach(var BUILD WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "package_test: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

include(${CMAKE_CURRENT_LIST_DIR}/run_command.cmake)
function(expect_in text what)
  foreach(item ${ARGN})
    string(FIND "${text}" "${item}" at)
    if(at LESS 0)
      message(FATAL_ERROR "${what} lacks '${item}':\n${text}")
    endif()
  endforeach()
endfunction()

run(cpack -G DEB --config ${BUILD}/CPackConfig.cmake -B ${WORK})
file(GLOB runtime ${WORK}/vbc_*_amd64.deb)
file(GLOB development ${WORK}/vbc-dev_*_amd64.deb)
if(NOT runtime OR NOT development)
  message(FATAL_ERROR "cpack made no vbc_*_amd64.deb and vbc-dev_*_amd64.deb in ${WORK}")
endif()

# Dependencies: found by dpkg-shlibdeps for vbc and its module, and the EGL driver by hand.
run(dpkg-deb -f ${runtime} Depends)
expect_in("${last_output}" "the runtime package's Depends"
  libtorch1.13 libvisp-core3.5 libopencv-core406 libopencv-videoio406 libsimbody3.7 libapriltag3
  libyaml-cpp0.7 libegl-mesa0 libgl1-mesa-dri)
run(dpkg-deb -c ${runtime})
expect_in("${last_output}" "the runtime package"
  ./usr/bin/vbc ./usr/lib/vbc/libvbc_policy_torch.so ./usr/share/vbc/assets/models/default/model.onnx
  ./usr/share/vbc/assets/demo/scene.mp4 ./usr/share/vbc/assets/scenarios/sort3.yaml)
if(last_output MATCHES "testdata|/include/|\\.a\n")
  message(FATAL_ERROR "the runtime package carries test data or development files:\n${last_output}")
endif()
run(dpkg-deb -f ${development} Depends)
expect_in("${last_output}" "the development package's Depends" "vbc (=" libvisp-dev libopencv-dev)
run(dpkg-deb -c ${development})
expect_in("${last_output}" "the development package"
  ./usr/lib/cmake/vbc/vbcConfig.cmake ./usr/include/vbc/control/visual_servo.hpp ./usr/lib/libvbc_control.a)

# The unpacked runtime package works where it lies: assets and module relative to its bin/.
run(dpkg-deb -x ${runtime} ${WORK}/root)
set(vbc ${WORK}/root/usr/bin/vbc)
run(${CMAKE_COMMAND} -E env --unset=VBC_ASSETS ${vbc} sim --help)
expect_in("${last_output}" "the packaged vbc's defaults" "${WORK}/root/usr/share/vbc/assets/scenarios/sort3.yaml")
run(${CMAKE_COMMAND} -E env --unset=VBC_ASSETS ${vbc} --log-level warn run --no-execute
    --out ${WORK}/run --json ${WORK}/run.json)
message(STATUS "package_test: vbc and vbc-dev built, dependencies declared, the unpacked vbc runs")
