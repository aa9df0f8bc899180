# Start-up of the vbc executable beside the same commands with LibTorch preloaded, as when vbc
# linked it (BENCHMARKS.md "## start-up").
vbc_add_benchmark(startup LIBS vbc::perception)
find_library(VBC_LIBTORCH_CPU torch_cpu REQUIRED)
target_compile_definitions(bench_startup PRIVATE VBC_BINARY="$<TARGET_FILE:vbc>"
  VBC_LIBTORCH="${VBC_LIBTORCH_CPU}")
add_dependencies(bench_startup vbc)
