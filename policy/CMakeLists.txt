# vbc_policy: behaviour-cloning datasets, preprocessing, CNN training (LibTorch), ONNX export
# (libonnx) and inference (OpenCV DNN). LibTorch, libonnx and nlohmann-json are private: no
# type of theirs appears in include/. Must not use perception, control or sim.
# Only torch_net.cpp and trainer.cpp include LibTorch (its headers are slow to compile).
vbc_add_component(policy
  SOURCES
    src/baselines.cpp
    src/cifar10.cpp
    src/dataset.cpp
    src/dataset_info.cpp
    src/dataset_merge.cpp
    src/episode_dataset.cpp
    src/episode_writer.cpp
    src/evaluation.cpp
    src/frames_csv.cpp
    src/idx.cpp
    src/image_folder.cpp
    src/loader.cpp
    src/model_info.cpp
    src/onnx_export.cpp
    src/plots.cpp
    src/policy_config.cpp
    src/policy_model.cpp
    src/preprocess.cpp
    src/torch_net.cpp
    src/trainer.cpp
  PUBLIC_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_dnn opencv_ml
  PRIVATE_DEPS vbc::common ${TORCH_LIBRARIES} onnx onnx_proto nlohmann_json::nlohmann_json Threads::Threads
    ZLIB::ZLIB)

# The temporal filter of predicted phases used in the loop (app's learned policy).
target_sources(vbc_policy PRIVATE src/phase_filter.cpp)
