#pragma once

#include <cstddef>
#include <cstdint>

namespace phasefusion::io {

// IEEE 754 binary16 <-> binary32 for model files stored in half precision: round to nearest even,
// overflow to infinity, subnormals kept, NaN stays NaN. Bit-level, so every machine agrees.
uint16_t float_to_half(float value);
float half_to_float(uint16_t bits);

// n halves at `in` (little-endian, any alignment: bundle entries may be unaligned) widened into
// out[0, n), bit for bit what half_to_float gives (signalling NaNs included). Uses F16C where the
// CPU and OS have it (a 16 MB model's weights in a few ms), else the scalar code.
void half_to_float(const void* in, float* out, size_t n);

}  // namespace phasefusion::io
