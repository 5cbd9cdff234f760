#pragma once

#include <cstdint>

namespace phasefusion::io {

// IEEE 754 binary16 <-> binary32 for model files stored in half precision: round to nearest even,
// overflow to infinity, subnormals kept, NaN stays NaN. Bit-level, so every machine agrees.
uint16_t float_to_half(float value);
float half_to_float(uint16_t bits);

}  // namespace phasefusion::io
