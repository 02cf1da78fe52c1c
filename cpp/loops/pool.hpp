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
#include <cerrno>
#include <cstdlib>
#include <mutex>
#include <system_error>
#include <thread>
#include <type_traits>
#include <vector>

#include <pthread.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <sched.h>
#include <unistd.h>

#include "loops/fp_flags.hpp"
#include "loops/layout.hpp"

namespace quatkit::loops {

// Never destroyed once a worker has started (pool() leaks it on purpose, and a fork
// abandons it): its workers are joinable threads that only end with the process.
class thread_pool {
 public:
  using range_fn = void (*)(void* context, index_t begin, index_t end);

  explicit thread_pool(int threads) : threads_(std::max(1, threads)) {}

  int threads() const { return threads_.load(std::memory_order_relaxed); }

  // Workers beyond the new count are parked, not ended, so that switching between
  // counts (a benchmark of one thread against two) costs no thread start; a parked
  // worker sleeps on a condition of its own, which the calls never notify.
  void set_threads(int n) {
    std::lock_guard<std::mutex> submit(submit_);  // no call is sharing out pieces now
    const int before = threads(), now = std::max(1, n);
    if (now == before) return;  // (a benchmark sets the count before every call)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      threads_.store(now, std::memory_order_relaxed);
    }
    if (now > before)
      park_.notify_all();
    else
      wake_.notify_all();  // those now beyond the count go to park
  }

  // Runs fn(context, b, e) over pieces [b, e) that tile [begin, end), each starting
  // at begin plus a multiple of `grain` and at least `least` long (the last excepted).
  // The calling thread and the workers take pieces from a shared counter until none
  // is left, each piece half the remainder's share per thread (guided scheduling):
  // a worker that wakes late, or a core the machine lends elsewhere for a while, gets
  // less, instead of the whole call waiting for a fixed half. The caller starts as
  // soon as it has posted the job (where a worker sleeps, the notify itself holds it:
  // see worker_spin) and waits only for pieces already taken, never for a worker to
  // wake.
  //
  // When another call holds the pool (several Python threads at once), this call
  // takes every piece itself: never a deadlock, never idle. Floating-point flags
  // raised on the workers are raised again here, where numpy looks for them.
  void run(range_fn fn, void* context, index_t begin, index_t end, index_t grain, index_t least) {
    std::unique_lock<std::mutex> submit(submit_, std::try_to_lock);
    if (submit.owns_lock() && threads() > 1) start_workers(threads() - 1);
    const index_t grains = (end - begin + grain - 1) / grain;
    const int helpers = submit.owns_lock() ? std::min(threads() - 1, static_cast<int>(workers_.size())) : 0;
    if (helpers <= 0 || static_cast<std::uint64_t>(grains) > offset_mask) {
      fn(context, begin, end);
      return;
    }
    const std::uint64_t generation = generation_.load(std::memory_order_relaxed) + 1;
    const job j{fn,     context, begin, end, grain, grains, (std::max(grain, least) + grain - 1) / grain,
                static_cast<index_t>(helpers) + 1, tag_of(generation), control_word()};
    flags_.store(0, std::memory_order_relaxed);
    unfinished_.store(end - begin, std::memory_order_relaxed);
    next_.store(j.tag, std::memory_order_relaxed);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = j;
      generation_.store(generation, std::memory_order_release);
    }
    wake_.notify_all();
    take_pieces(j, false);
    wait_until([this] { return unfinished_.load(std::memory_order_acquire) == 0; }, done_, done_spin);
    if (const int flags = flags_.load(std::memory_order_relaxed)) fp_flags_raise(flags);
  }

 private:
  // next_ holds the job's tag (its generation's low 32 bits) above the offset, in
  // grains from begin, of the first piece not yet taken. A worker claims a piece
  // only by a compare-exchange that sees its own job's tag: one that wakes late,
  // after its job has ended and others have been posted, fails it, and never calls
  // an old job's function, whose context may be gone, nor counts into a new job.
  static constexpr std::uint64_t offset_mask = 0xffffffff;
  static std::uint64_t tag_of(std::uint64_t generation) { return generation << 32; }

  struct job {
    range_fn fn;
    void* context;
    index_t begin, end, grain, grains, least_grains, threads;
    std::uint64_t tag;
    unsigned control;  // the caller's rounding mode and denormal handling
  };

  // The caller's floating-point control (MXCSR without its flags): workers compute
  // under it, so that a rounding mode or flush-to-zero set by the caller's thread
  // (a library built with -ffast-math sets FTZ/DAZ) gives the same bits whichever
  // thread computes an element.
#if defined(__SSE2__) && defined(__x86_64__)
  static unsigned control_word() { return _mm_getcsr() & ~static_cast<unsigned>(0x3f); }
  static void adopt_control_word(unsigned control) { _mm_setcsr(control); }
#else
  static unsigned control_word() { return static_cast<unsigned>(std::fegetround()); }
  static void adopt_control_word(unsigned control) { std::fesetround(static_cast<int>(control)); }
#endif

  // How long a thread spins (a pause per turn, a yield every few µs) before it sleeps:
  // a worker after its part, so that calls which follow within that time find it
  // awake; the caller waiting for the last part. Waking a sleeping worker is dear on
  // a virtual machine: the notify alone holds the caller for the futex wake of a
  // halted vCPU, and the worker takes its first piece well after the post, longer
  // than a mid-sized call takes on one thread. Spinning 2 ms keeps the workers awake
  // across the short pauses between the calls of a loop (docs/performance.md).
  static constexpr std::chrono::microseconds worker_spin{2000}, done_spin{2000};

  static void pause() {
#if defined(__SSE2__)
    _mm_pause();
#endif
  }

  // Spins on `ready` for up to `spin`, then sleeps on `cv` (the notifier takes mutex_
  // after making `ready` true, so the wake-up cannot be lost).
  template <class Ready> void wait_until(Ready ready, std::condition_variable& cv, std::chrono::microseconds spin) {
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
        std::unique_lock<std::mutex> lock(mutex_);
        cv.wait(lock, ready);
        return;
      }
    }
  }

  // Takes pieces of `j` until none is left. Each piece is a whole number of grains
  // from begin, so every boundary lies on the grain's grid (the last piece ends at end).
  void take_pieces(const job& j, bool worker) {
    std::uint64_t at = next_.load(std::memory_order_relaxed);
    for (;;) {
      if ((at & ~offset_mask) != j.tag) return;  // another job's counter: this one has ended
      const index_t taken = static_cast<index_t>(at & offset_mask);
      if (taken >= j.grains) return;
      const index_t left = j.grains - taken;
      const index_t piece = std::min(left, std::max(j.least_grains, (left + 2 * j.threads - 1) / (2 * j.threads)));
      if (!next_.compare_exchange_weak(at, at + static_cast<std::uint64_t>(piece), std::memory_order_relaxed)) continue;
      const index_t b = j.begin + taken * j.grain, e = std::min(j.end, b + piece * j.grain);
      if (worker) fp_flags_clear();
      j.fn(j.context, b, e);
      if (worker) {
        if (const int raised = fp_flags_raised()) flags_.fetch_or(raised, std::memory_order_relaxed);
        if (unfinished_.fetch_sub(e - b, std::memory_order_acq_rel) == e - b) {
          std::lock_guard<std::mutex> lock(mutex_);
          done_.notify_one();
        }
      } else {
        unfinished_.fetch_sub(e - b, std::memory_order_acq_rel);
      }
      at = next_.load(std::memory_order_relaxed);
    }
  }

  // A new worker starts from the generation current now, so the job about to be
  // posted (generation + 1) is one it will see. Where the system refuses a thread (a
  // process or thread limit), the pool goes on with those it has, down to none (then
  // the caller computes alone).
  void start_workers(int count) {
    while (static_cast<int>(workers_.size()) < count) {
      const std::uint64_t current = generation_.load(std::memory_order_acquire);
      const int index = static_cast<int>(workers_.size());
      try {
        workers_.emplace_back([this, index, current] { work(index, current); });
      } catch (const std::system_error&) {
        return;
      }
    }
  }

  // Worker `index` (0 for the first) serves while index < threads() - 1. It never
  // ends: the pool lives as long as the process (or until a fork abandons it).
  void work(int index, std::uint64_t seen) {
    const auto active = [this, index] { return index < threads() - 1; };
    for (;;) {
      if (!active()) {
        std::unique_lock<std::mutex> lock(mutex_);
        park_.wait(lock, active);
        // `seen` stays as it was: the newest job is read next, and taken part in if it
        // is still open and counted this worker in (set_threads raised the count and a
        // call came at once, before this thread was back).
      }
      wait_until([&] { return generation_.load(std::memory_order_acquire) != seen || !active(); }, wake_, worker_spin);
      if (!active()) continue;
      job j;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        seen = generation_.load(std::memory_order_relaxed);
        j = job_;
      }
      if (index >= j.threads - 1) continue;  // not one of this job's helpers
      adopt_control_word(j.control);
      take_pieces(j, true);
    }
  }

  std::atomic<int> threads_;
  std::mutex submit_;  // one split call at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_, park_;
  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> generation_{0};
  job job_{};
  std::atomic<std::uint64_t> next_{0};  // the job's tag and the grains taken (see offset_mask)
  std::atomic<index_t> unfinished_{0};  // elements of the job not yet computed
  std::atomic<int> flags_{0};
};

// The most threads a pool may be given: 4 × the machine's online CPUs (Python's
// os.cpu_count()), at most 1024. More only adds threads that wait for a core.
inline int max_thread_count() {
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  return static_cast<int>(std::min(1024L, 4 * std::max(1L, cpus)));
}

// QUATKIT_NUM_THREADS as a count: a decimal integer from 1 to max_thread_count()
// (surrounding blanks allowed); 0 when unset or anything else.
inline int thread_count_from_environment() {
  const char* env = std::getenv("QUATKIT_NUM_THREADS");
  if (env == nullptr) return 0;
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(env, &end, 10);
  while (end != env && (*end == ' ' || *end == '\t' || *end == '\n')) ++end;
  if (end == env || *end != '\0' || errno != 0 || n < 1 || n > max_thread_count()) return 0;
  return static_cast<int>(n);
}

// QUATKIT_NUM_THREADS when valid (thread_count_from_environment), else the CPUs this
// process may run on (its affinity mask).
inline int default_thread_count() {
  if (const int n = thread_count_from_environment()) return n;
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

// Installed by a compare-exchange rather than under a mutex: a fork() while another
// thread held such a mutex would leave the child's copy locked forever.
inline thread_pool& pool() {
  thread_pool* p = pool_slot().load(std::memory_order_acquire);
  if (p) return *p;
  static const bool registered = [] {
    pthread_atfork(nullptr, nullptr, [] {
      // A child that forks again before using the pool passes the count on as it got it.
      if (thread_pool* old = pool_slot().load(std::memory_order_relaxed))
        forked_thread_count().store(old->threads(), std::memory_order_relaxed);
      pool_slot().store(nullptr, std::memory_order_relaxed);
    });
    return true;
  }();
  (void)registered;
  const int inherited = forked_thread_count().load(std::memory_order_relaxed);
  thread_pool* fresh = new thread_pool(inherited > 0 ? inherited : default_thread_count());
  if (pool_slot().compare_exchange_strong(p, fresh, std::memory_order_acq_rel, std::memory_order_acquire)) return *fresh;
  delete fresh;  // another thread's came first (no thread of it had started)
  return *p;
}

// Calls body(begin, end) over [0, n), splitting only at multiples of `grain`. The
// first elements run on the calling thread and are timed; only when the rest would
// take long enough to repay posting it to the pool is it shared, so small batches
// never pay for threads. Posting is cheap while a worker is still spinning from the
// previous call; waking a sleeping one costs the caller its notify and brings the
// worker late (see thread_pool::worker_spin), but the caller does not wait for it: it
// starts on the pieces itself, and the worker takes what is left when it arrives.
template <class Body> void parallel_for(index_t n, index_t grain, Body&& body) {
  // Below this, the posting and the wait at the end are a tenth of the call or more.
  constexpr double worth_sharing_ns = 10e3;
  // The shortest piece: taking one costs an atomic exchange on a line both cores use.
  constexpr double shortest_piece_ns = 2e3;
  // One block, timed alone: the caller computes it before anything is shared, so it is
  // the serial part of every shared call, and one block keeps that short.
  const index_t probe = grain;
  thread_pool& tp = pool();
  if (tp.threads() <= 1 || n < 4 * probe) {
    body(index_t(0), n);
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  body(index_t(0), probe);
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  const double ns_per_element = ns / static_cast<double>(probe);
  const index_t rest = n - probe;
  if (ns_per_element * static_cast<double>(rest) < worth_sharing_ns) {
    body(probe, n);
    return;
  }
  const index_t least = static_cast<index_t>(std::min(static_cast<double>(rest), shortest_piece_ns / std::max(ns_per_element, 1e-3)));
  using body_t = std::remove_reference_t<Body>;
  tp.run([](void* b, index_t begin, index_t end) { (*static_cast<body_t*>(b))(begin, end); },
         const_cast<void*>(static_cast<const void*>(&body)), probe, n, grain, least);
}

}  // namespace quatkit::loops
