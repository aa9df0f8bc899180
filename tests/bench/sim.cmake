# sim benchmarks: physics and rendering speed on sort3 (BENCHMARKS.md "## sim").
vbc_add_benchmark(sim LIBS vbc::app_io vbc::sim)
