#pragma once

#include <cstddef>
#include <cstdint>

namespace phasefusion::infer {

// The samplers' Gaussian noise, one stream per seed, shared by the libtorch and the torch-free
// sampler so that one seed gives the same motion on both (at::randn's stream belongs to libtorch and
// cannot be reproduced without it). xoshiro256** (Blackman & Vigna) seeded by splitmix64, and the
// Box-Muller transform in double precision, both values of a pair used in order: every platform
// with IEEE doubles and a correctly rounded-enough libm draws the same floats.
class NormalRng {
  public:
    explicit NormalRng(uint64_t seed);

    uint64_t next_u64();
    float next();  // one N(0, 1) value
    void fill(float* out, size_t n);

  private:
    uint64_t s_[4];
    double spare_   = 0;
    bool has_spare_ = false;
};

}  // namespace phasefusion::infer
