# The policy CNN: training images/s and single-crop latency of both presets, OpenCV DNN against
# LibTorch eager, in one run.
vbc_add_benchmark(policy LIBS vbc::policy_torch)
# Writes the generated coloured-shapes data sets that the paper-vs-fast table of BENCHMARKS.md
# trains and evaluates on (the same generator as the tests).
add_executable(policy_make_shapes ${CMAKE_CURRENT_SOURCE_DIR}/policy_make_shapes.cpp)
target_link_libraries(policy_make_shapes PRIVATE vbc::policy vbc_warnings)
target_include_directories(policy_make_shapes PRIVATE ${PROJECT_SOURCE_DIR}/tests/policy)
set_target_properties(policy_make_shapes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
