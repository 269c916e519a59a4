// What fresh memory costs on this machine: allocates GB gigabytes, writes
// one byte per page (the first touch: the kernel clears each page, and on a
// VM whose balloon reports free pages the hypervisor backs it again), frees
// it, then does the same once more (pages the guest now holds). Prints JSON.
// bench/README.md ("Scale, third round") reads the two rates: a large grid's
// first frame touches gigabytes for the first time.
#include <sys/mman.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace {

double touch_gb_per_s(size_t bytes) {
  const auto t = std::chrono::steady_clock::now();
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    std::fprintf(stderr, "bench_first_touch: cannot map %zu bytes\n", bytes);
    std::exit(1);
  }
  volatile char* c = static_cast<volatile char*>(p);
  for (size_t i = 0; i < bytes; i += 4096) c[i] = 1;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  munmap(p, bytes);
  return double(bytes) / 1e9 / s;
}

}  // namespace

int main(int argc, char** argv) {
  const double gb = argc > 1 ? std::atof(argv[1]) : 2.0;
  if (!(gb > 0) || gb > 1024) {
    std::fprintf(stderr, "usage: bench_first_touch [GB, default 2]\n");
    return 2;
  }
  const size_t bytes = size_t(gb * 1e9);
  const double first = touch_gb_per_s(bytes);
  const double again = touch_gb_per_s(bytes);
  std::printf("{\"gb\": %.2f, \"first_touch_gb_per_s\": %.3f, \"second_touch_gb_per_s\": %.3f}\n", gb, first, again);
  return 0;
}
