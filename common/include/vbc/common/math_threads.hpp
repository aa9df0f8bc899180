#pragma once
/// @file
/// One thread for the OpenMP and OpenBLAS parallel regions of the libraries under vbc.
///
/// Debian builds ViSP with OpenMP, and ViSP inverts its small matrices through GSL and the
/// system BLAS. When that BLAS is OpenBLAS (libopenblas0-openmp, which `vbc train` wants),
/// every 6x6 inverse of a servo or inverse-kinematics step opens an OpenMP team, whose
/// threads then spin: a scripted episode took 0.26 CPU seconds per simulated second instead
/// of 0.15 (BENCHMARKS.md "closed loop"). vbc parallelises over episodes (worker processes),
/// so inside a process one math thread is the right number; training sets its own count.

namespace vbc::common {

/// Sets the OpenMP thread count of the calling thread (libgomp's omp_set_num_threads) and
/// OpenBLAS's (openblas_set_num_threads) to one, for whichever of them the process has
/// loaded; a no-op for those it has not. Call it early, from the main thread.
void use_one_math_thread();

}  // namespace vbc::common
