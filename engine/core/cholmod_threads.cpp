#include "engine/core/cholmod_threads.hpp"

#include <SuiteSparse_config.h>
#include <dlfcn.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "engine/core/huge_pages.hpp"

namespace plushie {

namespace {

std::mutex& cholmod_mutex() {
  static std::mutex m;
  return m;
}

void keep_openmp_serial_on_this_thread() {
  thread_local bool done = false;
  if (done) return;
  done = true;
  // Looked up at run time: libgomp is there only as CHOLMOD's dependency.
  using SetLevels = void (*)(int);
  static const auto set = reinterpret_cast<SetLevels>(dlsym(RTLD_DEFAULT, "omp_set_max_active_levels"));
  if (set) set(0);
}

// CHOLMOD's factor of a 200k-vertex pattern is over 100 MB, allocated afresh at each analysis: on 4 KiB
// pages its first touch costs a page fault per page (see huge_pages.hpp). Its large blocks come from
// huge pages instead; free() releases both kinds.
void* huge_malloc(size_t bytes) { return bytes < kHugePage ? std::malloc(bytes) : allocate_huge(bytes); }

void* huge_calloc(size_t count, size_t size) {
  if (size != 0 && count > static_cast<size_t>(-1) / size) return nullptr;
  if (count * size < kHugePage) return std::calloc(count, size);
  void* p = huge_malloc(count * size);
  if (p) std::memset(p, 0, count * size);
  return p;
}

void install_cholmod_allocator() {
  static std::once_flag once;
  std::call_once(once, [] {
    SuiteSparse_config.malloc_func = huge_malloc;
    SuiteSparse_config.calloc_func = huge_calloc;
  });
}

}  // namespace

std::atomic<int64_t> g_wait_ns{0}, g_waits{0}, g_locks{0}, g_calls{0};

CholmodGuard::CholmodGuard(bool supernodal) : lock_(cholmod_mutex(), std::defer_lock) {
  g_calls.fetch_add(1, std::memory_order_relaxed);
  if (supernodal) g_locks.fetch_add(1, std::memory_order_relaxed);
  if (supernodal && !lock_.try_lock()) {
    const auto t0 = std::chrono::steady_clock::now();
    lock_.lock();
    const auto waited = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0);
    g_wait_ns.fetch_add(waited.count(), std::memory_order_relaxed);
    g_waits.fetch_add(1, std::memory_order_relaxed);
  }
  install_cholmod_allocator();
  keep_openmp_serial_on_this_thread();
}

CholmodWaits cholmod_waits() {
  return {g_wait_ns.load(std::memory_order_relaxed), g_waits.load(std::memory_order_relaxed),
          g_locks.load(std::memory_order_relaxed), g_calls.load(std::memory_order_relaxed)};
}

}  // namespace plushie
