#pragma once

#include <cstddef>

#include "infer/weights.h"

namespace phasefusion::infer {

// A Linear's weight W [out, in] laid out for y [rows, out] += x [rows, in] W^T with a few rows of x
// (the denoiser's dozen tokens times the guidance passes, the text encoder's words): panels of
// kPanel outputs, each stored input-major ([in][kPanel]), the last one zero-padded. A panel's
// columns then come from one contiguous stream, and each input value of x, broadcast once, meets a
// whole row of the panel in registers: no packing per call (OpenBLAS packs its operand every call,
// for a dozen rows most of the work, and on the paper model's 67 MB a step, all of it).
class PackedMatrix {
  public:
    static constexpr int kPanel = 32;

    PackedMatrix() = default;
    // From W [out, in], row-major, as torch.nn.Linear stores it.
    static PackedMatrix pack(const float* w, int out, int in);

    int out() const { return out_; }
    int in() const { return in_; }
    int n_panels() const { return (out_ + kPanel - 1) / kPanel; }
    size_t bytes() const { return data_.size() * sizeof(float); }
    // W[o, i], read back from the panels.
    float at(int o, int i) const;

    // C [rows, out] += A [rows, in] W^T, for the outputs of panels [panel_begin, panel_end) only
    // (threads split a product by panels: every output is summed by one thread in one order, so
    // the result does not depend on how many threads there are).
    void multiply_add(const float* A, int rows, float* C, int panel_begin, int panel_end) const;

  private:
    Weights data_;  // [n_panels][in][kPanel]
    int out_ = 0, in_ = 0;
};

// Which kernel multiply_add runs on this CPU: "avx512", "avx2", "simd128" (WebAssembly) or
// "portable". The override (tests: every kernel on one machine) takes one of those names, or "" for
// the CPU's best.
const char* packed_kernel_name();
void override_packed_kernel(const char* name);

}  // namespace phasefusion::infer
