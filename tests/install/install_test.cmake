# Installs the build tree to a fresh prefix, builds and runs a project outside vbc against the
# installed CMake package (find_package(vbc), vbc::perception, vbc::control), and runs the
# installed vbc, which must find its assets under the prefix.
# Run as: cmake -DBUILD=<build dir> -DSOURCE=<repo> -DWORK=<scratch dir> -P install_test.cmake
foreach(var BUILD SOURCE WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "install_test: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)

include(${CMAKE_CURRENT_LIST_DIR}/run_command.cmake)

run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})
foreach(f bin/vbc lib/vbc/libvbc_policy_torch.so share/vbc/assets/scenarios/sort3.yaml
          share/vbc/assets/models/default/model.onnx include/vbc/control/visual_servo.hpp
          lib/cmake/vbc/vbcConfig.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install lacks ${f}")
  endif()
endforeach()
if(EXISTS ${prefix}/share/vbc/assets/testdata)
  message(FATAL_ERROR "the test data was installed")
endif()

run(${CMAKE_COMMAND} -S ${SOURCE}/tests/install/consumer -B ${WORK}/consumer -G Ninja
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK}/consumer)
run(${WORK}/consumer/consumer)
message(STATUS "consumer: ${last_output}")

# The installed vbc takes its defaults from the prefix, not from the source tree.
run(${CMAKE_COMMAND} -E env --unset=VBC_ASSETS ${prefix}/bin/vbc sim --help)
string(FIND "${last_output}" "${prefix}/share/vbc/assets/scenarios/sort3.yaml" at)
if(at LESS 0)
  message(FATAL_ERROR "the installed vbc's default scenario is not under the prefix:\n${last_output}")
endif()
# `vbc run` on the bundled demo, all from the prefix: video, camera, scene, scenario, model
# (perception and task extraction; --no-execute skips the simulation to keep the test short).
run(${CMAKE_COMMAND} -E env --unset=VBC_ASSETS ${prefix}/bin/vbc --log-level warn run --no-execute
    --out ${WORK}/run --json ${WORK}/run.json)
file(READ ${WORK}/run.json report)
string(JSON video GET "${report}" video)
string(JSON model GET "${report}" model)
if(NOT video STREQUAL "${prefix}/share/vbc/assets/demo/scene.mp4" OR NOT model MATCHES "^${prefix}/")
  message(FATAL_ERROR "vbc run did not take the demo and model from the prefix: ${video}, ${model}")
endif()

# Start-up: vbc does not link LibTorch; `vbc train` loads the training module from the prefix.
run(readelf -d ${prefix}/bin/vbc)
if(last_output MATCHES "libtorch|libc10")
  message(FATAL_ERROR "the installed vbc links LibTorch, which every command would pay to load")
endif()
run(${CMAKE_COMMAND} -E env --unset=VBC_TORCH_MODULE ${prefix}/bin/vbc --log-level warn train
    --data ${SOURCE}/assets/testdata/policy/episodes_min --input-size 16 --epochs 1 --batch 8
    --threads 1 --out ${WORK}/model)
if(NOT EXISTS ${WORK}/model/model.onnx)
  message(FATAL_ERROR "the installed vbc train wrote no model.onnx")
endif()
message(STATUS "install_test: installed, consumer built and run, installed vbc finds its assets and its training module")
