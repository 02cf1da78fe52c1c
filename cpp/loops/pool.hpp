// A persistent thread pool for splitting a ufunc's outer loop.
//
// Why our own: an OpenMP runtime inside an extension clashes with other extensions'
// runtimes and does not survive fork(); this pool is a few condition variables,
// started lazily, recreated in a forked child, and never touches Python.
//
// Results never depend on the thread count: every element is computed by the same
// instructions whichever part of the split it falls in.
#pragma once

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <cstdint>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include <pthread.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <sched.h>

#include "loops/layout.hpp"

namespace quatkit::loops {

// The floating-point exceptions numpy reports as warnings.
inline constexpr int reported_fp_flags = FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW | FE_UNDERFLOW;

// Those flags read, cleared and raised through the SSE control register alone, where
// there is one: the kernels compute in SSE/AVX registers only (x86-64 uses no x87 for
// float or double), while <cfenv> also stores and reloads the x87 environment
// (fnstenv, fldenv): a test-clear-test round took 108 ns against 18 ns (Zen 3), paid
// for every 256-element block and by every worker on every call. numpy reads them
// back with fetestexcept, which includes these bits. glibc's FE_* bits are MXCSR's.
#if defined(__SSE2__) && defined(__x86_64__)
static_assert(FE_INVALID == 0x01 && FE_DIVBYZERO == 0x04 && FE_OVERFLOW == 0x08 && FE_UNDERFLOW == 0x10,
              "FE_* are MXCSR's status bits");
inline int fp_flags_raised() { return static_cast<int>(_mm_getcsr()) & reported_fp_flags; }
inline void fp_flags_clear() { _mm_setcsr(_mm_getcsr() & ~static_cast<unsigned>(reported_fp_flags)); }
inline void fp_flags_raise(int flags) { _mm_setcsr(_mm_getcsr() | static_cast<unsigned>(flags & reported_fp_flags)); }
#else
inline int fp_flags_raised() { return std::fetestexcept(reported_fp_flags); }
inline void fp_flags_clear() { std::feclearexcept(reported_fp_flags); }
inline void fp_flags_raise(int flags) { std::feraiseexcept(flags & reported_fp_flags); }
#endif

class thread_pool {
 public:
  using part_fn = void (*)(void* context, int part, int parts);

  explicit thread_pool(int threads) : threads_(std::max(1, threads)) {}

  int threads() const { return threads_.load(std::memory_order_relaxed); }

  // True while at least one worker is still spinning after its last part: a call
  // posted now starts on it within a microsecond instead of a futex wake-up (which
  // takes 20-70 µs on a virtual machine like ours).
  bool hot() const { return spinning_.load(std::memory_order_relaxed) > 0; }

  // Wakes the workers without giving them anything, so that they spin for the next
  // call: for a call that is too short to repay a futex wake-up but would be worth
  // splitting once they are awake. The caller does not wait for them.
  void warm() {
    std::unique_lock<std::mutex> submit(submit_, std::try_to_lock);
    if (!submit.owns_lock() || threads() <= 1) return;
    start_workers(threads() - 1);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = nullptr, context_ = nullptr, parts_ = 0;
      generation_.store(generation_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    }
    wake_.notify_all();
  }

  void set_threads(int n) {
    std::lock_guard<std::mutex> submit(submit_);
    stop_workers();
    threads_.store(std::max(1, n), std::memory_order_relaxed);
  }

  // Runs fn(context, part, parts) for part = 0 .. parts-1, part 0 on the calling
  // thread. When another call holds the pool (several Python threads at once), this
  // one runs all parts itself rather than wait: never a deadlock, never idle.
  // Floating-point flags raised on the workers are raised again here, where numpy
  // looks for them.
  void run(part_fn fn, void* context, int parts) {
    std::unique_lock<std::mutex> submit(submit_, std::try_to_lock);
    if (!submit.owns_lock() || parts <= 1) {
      for (int p = 0; p < parts; ++p) fn(context, p, parts);
      return;
    }
    start_workers(parts - 1);
    // Every worker answers every job (those without a part at once), so none can
    // still be reading this job's fields when the next one writes them.
    flags_.store(0, std::memory_order_relaxed);
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = fn, context_ = context, parts_ = parts;
      generation_.store(generation_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
    }
    wake_.notify_all();
    fn(context, 0, parts);
    wait_until([this] { return pending_.load(std::memory_order_acquire) == 0; }, done_, done_spin);
    if (const int flags = flags_.load(std::memory_order_relaxed)) fp_flags_raise(flags);
  }

 private:
  // How long a thread spins (a pause per turn) before it sleeps: a worker after its
  // part, so that back-to-back calls find it awake; the caller waiting for the last part.
  static constexpr std::chrono::microseconds worker_spin{200}, done_spin{2000};

  static void pause() {
#if defined(__SSE2__)
    _mm_pause();
#endif
  }

  // Spins on `ready` for up to `spin`, then sleeps on `cv` (the notifier takes mutex_
  // after making `ready` true, so the wake-up cannot be lost). `awake`, if given,
  // counts this thread out while it sleeps.
  template <class Ready>
  void wait_until(Ready ready, std::condition_variable& cv, std::chrono::microseconds spin,
                  std::atomic<int>* awake = nullptr) {
    const auto start = std::chrono::steady_clock::now();
    for (int turn = 1; !ready(); ++turn) {
      pause();
      if (turn % 64 != 0) continue;
      // Every few microseconds, let a thread that waits for this core run: with more
      // threads than free cores (other work on the machine, QUATKIT_NUM_THREADS above
      // the CPU count) a spinning thread would otherwise keep the worker it waits for
      // off the CPU.
      std::this_thread::yield();
      if (std::chrono::steady_clock::now() - start > spin) {
        if (awake) awake->fetch_sub(1, std::memory_order_relaxed);
        std::unique_lock<std::mutex> lock(mutex_);
        cv.wait(lock, ready);
        if (awake) awake->fetch_add(1, std::memory_order_relaxed);
        return;
      }
    }
  }

  // A new worker starts from the generation current now, so the job about to be
  // posted (generation + 1) is one it will see.
  void start_workers(int count) {
    while (static_cast<int>(workers_.size()) < count) {
      const int part = static_cast<int>(workers_.size()) + 1;
      const std::uint64_t current = generation_.load(std::memory_order_acquire);
      workers_.emplace_back([this, part, current] { work(part, current); });
    }
  }

  void stop_workers() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true, std::memory_order_relaxed);
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
    workers_.clear();
    stop_.store(false, std::memory_order_relaxed);
  }

  void work(int part, std::uint64_t seen) {
    for (;;) {
      spinning_.fetch_add(1, std::memory_order_relaxed);
      wait_until(
          [&] {
            return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen;
          },
          wake_, worker_spin, &spinning_);
      spinning_.fetch_sub(1, std::memory_order_relaxed);
      if (stop_.load(std::memory_order_relaxed)) return;
      part_fn fn;
      void* context;
      int parts;
      {
        // The newest job, read together with its generation: a worker may skip a
        // wake-up call (warm) and see the job after it.
        std::lock_guard<std::mutex> lock(mutex_);
        seen = generation_.load(std::memory_order_relaxed);
        fn = fn_, context = context_, parts = parts_;
      }
      if (!fn) continue;  // a wake-up call: nothing to do, nobody waits for an answer
      if (part < parts) {
        fp_flags_clear();
        fn(context, part, parts);
        if (const int raised = fp_flags_raised()) flags_.fetch_or(raised, std::memory_order_relaxed);
      }
      if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.notify_one();
      }
    }
  }

  std::atomic<int> threads_;
  std::mutex submit_;  // one split call at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> generation_{0};
  part_fn fn_ = nullptr;
  void* context_ = nullptr;
  int parts_ = 0;
  std::atomic<int> pending_{0}, flags_{0}, spinning_{0};
  std::atomic<bool> stop_{false};
};

// CPUs this process may run on (its affinity mask), or QUATKIT_NUM_THREADS.
inline int default_thread_count() {
  if (const char* env = std::getenv("QUATKIT_NUM_THREADS")) {
    const int n = std::atoi(env);
    if (n > 0) return n;
  }
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

// The process's pool. After fork() the child has none of the parent's threads and
// possibly a mutex held by one of them, so it abandons the old pool (deliberately
// leaked: its threads do not exist to be joined) and builds a new one on first use,
// keeping the thread count.
inline std::atomic<thread_pool*>& pool_slot() {
  static std::atomic<thread_pool*> slot{nullptr};
  return slot;
}

inline std::atomic<int>& forked_thread_count() {
  static std::atomic<int> count{0};
  return count;
}

inline thread_pool& pool() {
  thread_pool* p = pool_slot().load(std::memory_order_acquire);
  if (p) return *p;
  static std::mutex creation;
  std::lock_guard<std::mutex> lock(creation);
  p = pool_slot().load(std::memory_order_acquire);
  if (!p) {
    static const bool registered = [] {
      pthread_atfork(nullptr, nullptr, [] {
        thread_pool* old = pool_slot().load(std::memory_order_relaxed);
        forked_thread_count().store(old ? old->threads() : 0, std::memory_order_relaxed);
        pool_slot().store(nullptr, std::memory_order_relaxed);
      });
      return true;
    }();
    (void)registered;
    const int inherited = forked_thread_count().load(std::memory_order_relaxed);
    p = new thread_pool(inherited > 0 ? inherited : default_thread_count());
    pool_slot().store(p, std::memory_order_release);
  }
  return *p;
}

// Calls body(begin, end) over [0, n), splitting only at multiples of `grain`. The
// first elements run on the calling thread and are timed; only when the rest would
// take long enough to repay handing half of it out is it split, so small batches
// never pay for threads. Handing out costs a microsecond or two while a worker is
// still spinning from the previous call, and a futex wake-up of a sleeping one
// (measured 20-70 µs here, a virtual machine) otherwise; the split pays only when
// half the rest is longer than that.
template <class Body> void parallel_for(index_t n, index_t grain, Body&& body) {
  constexpr double worth_splitting_hot_ns = 10e3, worth_splitting_cold_ns = 150e3;
  const index_t probe = 2 * grain;
  thread_pool& tp = pool();
  const int threads = tp.threads();
  if (threads <= 1 || n < 4 * probe) {
    body(index_t(0), n);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  body(index_t(0), probe);
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  const index_t rest = n - probe;
  const bool hot = tp.hot();
  const double rest_ns = ns * static_cast<double>(rest) / static_cast<double>(probe);
  if (rest_ns < (hot ? worth_splitting_hot_ns : worth_splitting_cold_ns)) {
    // Repeated calls of this size would split once the workers are awake.
    if (!hot && rest_ns >= worth_splitting_hot_ns) tp.warm();
    body(probe, n);
    return;
  }
  struct context_t {
    Body* body;
    index_t begin, count, grain;
  } context{&body, probe, rest, grain};
  tp.run(
      [](void* c, int part, int parts) {
        auto* ctx = static_cast<context_t*>(c);
        const index_t per_part = (ctx->count + parts - 1) / parts;
        const index_t share = (per_part + ctx->grain - 1) / ctx->grain * ctx->grain;
        const index_t b = std::min(ctx->count, share * part), e = std::min(ctx->count, share * (part + 1));
        if (b < e) (*ctx->body)(ctx->begin + b, ctx->begin + e);
      },
      &context, threads);
}

}  // namespace quatkit::loops
