#include "vbc/common/math_threads.hpp"

#include <dlfcn.h>

#include <initializer_list>

namespace vbc::common {

void use_one_math_thread() {
  // Looked up, not linked: vbc_common depends on no math library, and either may be absent.
  for (const char* name : {"omp_set_num_threads", "openblas_set_num_threads"}) {
    if (void* fn = dlsym(RTLD_DEFAULT, name)) reinterpret_cast<void (*)(int)>(fn)(1);
  }
}

}  // namespace vbc::common
