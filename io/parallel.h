#pragma once
// The readers' parallel loops (Plot3D conversion, page population): how many
// threads, and running a function once per thread.
#include <algorithm>
#include <thread>
#include <vector>

namespace gridlight {

// Every core, at most 16.
inline unsigned io_threads() { return std::min<unsigned>(std::max(1u, std::thread::hardware_concurrency()), 16); }

// fn(t) for t = 0 .. threads - 1 at once, t = 0 on the calling thread;
// returns when all have.
template <class F>
void run_on_threads(unsigned threads, const F& fn) {
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back([&fn, t] { fn(t); });
  fn(0u);
  for (std::thread& th : pool) th.join();
}

}  // namespace gridlight
