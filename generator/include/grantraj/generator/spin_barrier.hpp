// A barrier for the threads of one OpenMP region that waits by spinning. libgomp's
// barrier ends with a futex wake-up, a system call (1.2 us on the VMs we measure, a
// spinning barrier 0.4 us; bench/README.md 6). After a while it yields; threads that
// outnumber the CPUs this process may run on yield at once (spinning, 4 threads on 2
// CPUs ran 9x slower), as libgomp throttles its own spinning.
#pragma once
#include <sched.h>

#include <atomic>
#include <thread>

namespace grantraj::gen {

class SpinBarrier {
 public:
  SpinBarrier() = default;
  SpinBarrier(const SpinBarrier&) {}  // a copy is a fresh barrier (no thread waits on it)
  SpinBarrier& operator=(const SpinBarrier&) { return *this; }
  //! Returns once `threads` threads have called it.
  void wait(unsigned threads) {
    wait(threads, [] {});
  }
  //! The same, the last thread to arrive running `serial` before any returns: work of one
  //! thread between two phases without a second barrier.
  template <class Serial>
  void wait(unsigned threads, Serial&& serial) {
    const unsigned g = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      serial();
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(g + 1, std::memory_order_release);
      return;
    }
    for (unsigned spins = threads > cpus() ? kSpins : 0; generation_.load(std::memory_order_acquire) == g; ++spins) {
      if (spins < kSpins) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      } else {
        std::this_thread::yield();
      }
    }
  }

 private:
  static unsigned cpus() {
    static const unsigned n = [] {
      cpu_set_t set;
      return sched_getaffinity(0, sizeof set, &set) == 0 ? static_cast<unsigned>(CPU_COUNT(&set)) : 1u;
    }();
    return n;
  }
  static constexpr unsigned kSpins = 1u << 16;  // ~1 ms of pauses: longer than any wait of a step
  alignas(64) std::atomic<unsigned> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
};

}  // namespace grantraj::gen
