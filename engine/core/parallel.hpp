#pragma once
// The engine's parallel loops: oneTBB, or, in ThreadSanitizer builds, a small pool of std::threads.
//
// Debian's libtbb is not built with TSan, so the hand-offs inside its scheduler (a task and its copy of
// the loop body given to a worker, the worker's completion seen by the caller) are invisible to TSan,
// which then reports every loop as a race. In TSan builds (tools/build.sh with PLUSHIE_SANITIZE=thread)
// the loops below run the same bodies over the same blocks on a std::thread pool that TSan understands
// (mutex and condition-variable hand-offs), several blocks at once: two bodies of one loop that touch the
// same element are still reported. The flow-graph runner marks its hand-offs with a Baton. TBB's own
// accesses (in its headers) are suppressed by tests/tsan.supp; ours are not. docs/reliability.md.
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include <algorithm>
#include <cstdint>
#include <exception>

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>
#define PLUSHIE_TSAN 1
#endif

namespace plushie::par {

using Range = tbb::blocked_range<int32_t>;

// Happens-before along a chain of tasks that run one after another on any threads (a flow graph with one
// message in flight): each task takes the baton when it starts and passes it before it hands over. The
// token is a global, so a task reads nothing of its own before taking it. No-ops outside TSan builds.
inline char g_baton = 0;
struct Baton {
#ifdef PLUSHIE_TSAN
  static void take() { __tsan_acquire(&g_baton); }
  static void pass() { __tsan_release(&g_baton); }
#else
  static void take() {}
  static void pass() {}
#endif
};

#ifdef PLUSHIE_TSAN
namespace detail {
// Runs job(b) for every block b in [0, blocks) on three pool threads and the caller; one loop at a time.
class TsanPool {
 public:
  static TsanPool& get() {
    static TsanPool pool;
    return pool;
  }
  void run(int64_t blocks, const std::function<void(int64_t)>& job) {
    std::lock_guard one_loop(call_);
    std::unique_lock lk(m_);
    job_ = &job;
    next_ = 0;
    blocks_ = blocks;
    pending_ = blocks;
    ++generation_;
    work_.notify_all();
    work_on(lk);
    done_.wait(lk, [&] { return pending_ == 0; });
    job_ = nullptr;
  }
  ~TsanPool() {
    {
      std::lock_guard lk(m_);
      stop_ = true;
    }
    work_.notify_all();
    for (auto& t : threads_) t.join();
  }

 private:
  TsanPool() {
    for (int i = 0; i < 3; ++i)
      threads_.emplace_back([this] {
        std::unique_lock lk(m_);
        int64_t seen = 0;
        while (true) {
          work_.wait(lk, [&] { return stop_ || generation_ != seen; });
          if (stop_) return;
          seen = generation_;
          work_on(lk);
        }
      });
  }
  void work_on(std::unique_lock<std::mutex>& lk) {
    while (job_ && next_ < blocks_) {
      const int64_t b = next_++;
      const auto* job = job_;
      lk.unlock();
      (*job)(b);
      lk.lock();
      if (--pending_ == 0) done_.notify_all();
    }
  }
  std::mutex call_, m_;
  std::condition_variable work_, done_;
  std::vector<std::thread> threads_;
  const std::function<void(int64_t)>* job_ = nullptr;
  int64_t next_ = 0, blocks_ = 0, pending_ = 0, generation_ = 0;
  bool stop_ = false;
};

inline Range block(int32_t begin, int32_t end, int64_t grain, int64_t b) {
  return Range(static_cast<int32_t>(begin + b * grain), static_cast<int32_t>(std::min<int64_t>(end, begin + (b + 1) * grain)));
}
}  // namespace detail
#endif

// body(const Range&) for disjoint blocks of [begin, end), at most about `grain` long.
template <class Body>
void parallel_for(int32_t begin, int32_t end, int32_t grain, const Body& body) {
#ifdef PLUSHIE_TSAN
  if (end <= begin) return;
  const int64_t g = std::max<int32_t>(grain, 1), blocks = (int64_t(end) - begin + g - 1) / g;
  detail::TsanPool::get().run(blocks, [&](int64_t b) { body(detail::block(begin, end, g, b)); });
#else
  tbb::parallel_for(Range(begin, end, grain), body);
#endif
}

// A reduction over a fixed split: the same blocks and the same combination order for any thread count,
// so floating-point sums are bit-identical. body(const Range&, T acc) -> T; combine(T, T) -> T.
template <class T, class Body, class Combine>
T deterministic_reduce(int32_t begin, int32_t end, int32_t grain, T identity, const Body& body, const Combine& combine) {
#ifdef PLUSHIE_TSAN
  if (end <= begin) return identity;
  const int64_t g = std::max<int32_t>(grain, 1), blocks = (int64_t(end) - begin + g - 1) / g;
  std::vector<T> partial(static_cast<size_t>(blocks), identity);
  detail::TsanPool::get().run(blocks, [&](int64_t b) { partial[b] = body(detail::block(begin, end, g, b), identity); });
  T acc = identity;
  for (const T& p : partial) acc = combine(acc, p);
  return acc;
#else
  return tbb::parallel_deterministic_reduce(Range(begin, end, grain), identity, body, combine, tbb::simple_partitioner());
#endif
}

// Runs background() on one thread while the caller runs foreground() on the others (on one core,
// background() runs after it); returns when both are done, rethrowing what either threw (foreground's
// first). For serial work that can hide behind a parallel one: the parallel one's loops then leave a core
// to it instead of competing for both.
template <class Background, class Foreground>
void beside(const Background& background, const Foreground& foreground) {
  std::exception_ptr back_error, fore_error;
  auto back = [&] {
    try {
      background();
    } catch (...) {
      back_error = std::current_exception();
    }
  };
  auto fore = [&] {
    try {
      foreground();
    } catch (...) {
      fore_error = std::current_exception();
    }
  };
#ifdef PLUSHIE_TSAN
  std::thread other(back);
  fore();
  other.join();
#else
  tbb::task_group group;
  group.run(back);
  tbb::task_arena rest(std::max(1, tbb::this_task_arena::max_concurrency() - 1));
  rest.execute(fore);
  group.wait();
#endif
  if (fore_error) std::rethrow_exception(fore_error);
  if (back_error) std::rethrow_exception(back_error);
}

}  // namespace plushie::par
