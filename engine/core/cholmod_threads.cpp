#include "engine/core/cholmod_threads.hpp"

#include <dlfcn.h>


namespace plushie {

void keep_cholmod_on_calling_thread() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Looked up at run time: libgomp is there only as CHOLMOD's dependency. Max active levels 0 makes
    // every OpenMP region serial.
    using SetLevels = void (*)(int);
    if (auto* set = reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"))) set(0);
  });
}

std::mutex& cholmod_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace plushie
