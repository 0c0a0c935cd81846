#pragma once
// Parallel loops over independent samples. Each sample's result depends only on its index (and
// the seed), never on the thread that computed it, so results are bit-identical for any thread
// count. Random streams come from counter-based hashing, not from a shared generator.
#include <cstdint>

namespace freeswing {

int num_threads();
void set_num_threads(int n);  // n <= 0: all cores; InputError above caps::kMaxThreads (256)

// splitmix64: a stateless 64-bit mixer; hash(seed, index) gives independent streams.
inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A small counter-based generator for one sample: uniform doubles in [0, 1).
class SampleRng {
 public:
  SampleRng(std::uint64_t seed, std::uint64_t index)
      : state_(splitmix64(seed ^ splitmix64(index + 0x632BE59BD9B4E019ull))) {}
  double uniform() {
    state_ += 0x9E3779B97F4A7C15ull;
    return (splitmix64(state_) >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

}  // namespace freeswing
