# vbc_common: the few helpers every component and app layer shares (whole-or-nothing output
# files, silencing libraries that print to stdout, one math thread). Standard library and
# POSIX only; it may use nothing of vbc.
vbc_add_component(common
  SOURCES
    src/atomic_file.cpp
    src/math_threads.cpp
    src/silence_stdout.cpp)
target_link_libraries(vbc_common PRIVATE ${CMAKE_DL_LIBS})
