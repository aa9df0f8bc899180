# vbc_policy: behaviour-cloning datasets, preprocessing, CNN training, ONNX export and inference
# (OpenCV DNN). Must not use perception, control or sim. libonnx and nlohmann-json are private:
# no type of theirs appears in include/.
#
# Training and ONNX export need LibTorch, which costs 0.4 s of every start-up when linked.
# They live in a second library, the training module libvbc_policy_torch.so, which vbc does not
# link: train() and export_checkpoint() load it on first use (src/training_module.cpp).
vbc_add_component(policy
  SOURCES
    src/anticipation.cpp
    src/baselines.cpp
    src/cifar10.cpp
    src/dataset.cpp
    src/dataset_info.cpp
    src/dataset_merge.cpp
    src/episode_dataset.cpp
    src/episode_writer.cpp
    src/evaluation.cpp
    src/file_digest.cpp
    src/frames_csv.cpp
    src/idx.cpp
    src/image_folder.cpp
    src/loader.cpp
    src/model_info.cpp
    src/plots.cpp
    src/policy_config.cpp
    src/policy_model.cpp
    src/preprocess.cpp
    src/training_module.cpp
    src/training_schedule.cpp
    src/verify_dataset.cpp
  PUBLIC_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_dnn opencv_ml
  PRIVATE_DEPS vbc::common nlohmann_json::nlohmann_json Threads::Threads ZLIB::ZLIB ${CMAKE_DL_LIBS})

# The training module. Built where the install puts it relative to bin/ (lib/vbc/), so that the
# build tree's bin/vbc finds it as the installed one does.
set(VBC_TORCH_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/vbc)
add_library(vbc_policy_torch SHARED src/data_parallel.cpp src/onnx_export.cpp src/torch_module.cpp src/torch_net.cpp src/trainer.cpp)
add_library(vbc::policy_torch ALIAS vbc_policy_torch)
target_include_directories(vbc_policy_torch PRIVATE src)
target_link_libraries(vbc_policy_torch
  PUBLIC vbc_policy
  PRIVATE vbc::common ${TORCH_LIBRARIES} onnx onnx_proto nlohmann_json::nlohmann_json Threads::Threads
          vbc_warnings)
# The static libraries it carries (vbc_policy, vbc_common) stay private to it: the program that
# loads it keeps its own copies, and the two never bind to each other's symbols.
target_link_options(vbc_policy_torch PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(vbc_policy_torch PROPERTIES
  EXPORT_NAME policy_torch
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${VBC_TORCH_MODULE_DIR})
install(TARGETS vbc_policy_torch EXPORT vbcTargets LIBRARY DESTINATION ${VBC_TORCH_MODULE_DIR} COMPONENT runtime)
set(module_name ${CMAKE_SHARED_LIBRARY_PREFIX}vbc_policy_torch${CMAKE_SHARED_LIBRARY_SUFFIX})
file(RELATIVE_PATH module_relpath /${CMAKE_INSTALL_BINDIR} /${VBC_TORCH_MODULE_DIR}/${module_name})
set_source_files_properties(src/training_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "VBC_TORCH_MODULE_RELPATH=\"${module_relpath}\";VBC_TORCH_MODULE_NAME=\"${module_name}\"")

# The temporal filter of predicted phases used in the loop (app's learned policy).
target_sources(vbc_policy PRIVATE src/phase_filter.cpp)
