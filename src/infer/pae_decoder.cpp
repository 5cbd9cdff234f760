#include "infer/pae_decoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "infer/dense_ops.h"
#include "io/bundle_file.h"

namespace phasefusion::infer {

PAEDecoder::Conv PAEDecoder::read_conv(const io::BundleReader& r, const std::string& name) {
    auto t = r.tensor(name + ".weight");
    PF_EXPECT_INPUT(t.shape.size() == 3 && t.shape[2] % 2 == 1,
                    (Where{r.source(), 0, "entry " + name + ".weight"}),
                    "expected a 1-D convolution [out, in, odd kernel]");
    Conv c;
    c.out    = static_cast<int>(t.shape[0]);
    c.in     = static_cast<int>(t.shape[1]);
    c.kernel = static_cast<int>(t.shape[2]);
    // Read as the file has it, [out, in, kernel], then each output's [in, kernel] block transposed
    // in place through a small buffer: no second copy of the whole matrix.
    const size_t n = r.f32_size(name + ".weight", t.shape), n_block = static_cast<size_t>(c.in) * c.kernel;
    c.weight = Weights::make(n, [&](float* w) {
        r.f32_into(name + ".weight", t.shape, std::span(w, n));
        std::vector<float> block(n_block);
        for (int o = 0; o < c.out; ++o) {
            float* dst = w + o * n_block;
            std::copy(dst, dst + n_block, block.begin());
            for (int i = 0; i < c.in; ++i)
                for (int j = 0; j < c.kernel; ++j)
                    dst[static_cast<size_t>(j) * c.in + i] = block[static_cast<size_t>(i) * c.kernel + j];
        }
    });
    c.bias = read_weights(r, name + ".bias", {c.out});
    return c;
}

PAEDecoder PAEDecoder::read(const io::BundleReader& r, const std::string& p, const std::string& sp,
                            bool sin_only) {
    PAEDecoder d;
    d.sin_only_    = sin_only;
    d.frequencies_ = r.f32(p + "frequencies", {-1});
    d.mean_        = r.f32(sp + "stats.motion_mean", {-1});
    d.std_         = r.f32(sp + "stats.motion_std", {static_cast<int64_t>(d.mean_.size())});
    for (int i = 0; i < 4; ++i) d.layers_.push_back(read_conv(r, p + "decoder." + std::to_string(2 * i)));
    PF_EXPECT_INPUT(d.layers_.front().in == d.signal_channels() && d.layers_.back().out == d.feature_dim(),
                    (Where{r.source(), 0, "entry " + p + "decoder.0.weight"}),
                    "the decoder reads {} channels and writes {} features; the file's phases and statistics "
                    "say {} and {}",
                    d.layers_.front().in, d.layers_.back().out, d.signal_channels(), d.feature_dim());
    for (size_t i = 1; i < d.layers_.size(); ++i)
        PF_EXPECT_INPUT(d.layers_[i].in == d.layers_[i - 1].out, (Where{r.source(), 0, p + "decoder"}),
                        "layer {} reads {} channels, the layer before writes {}", 2 * i, d.layers_[i].in,
                        d.layers_[i - 1].out);
    return d;
}

void PAEDecoder::signal(const float* X, const float* k, const uint8_t* periodic, int T, float* out) const {
    const int M = n_phases(), C = signal_channels();
    constexpr double kTwoPi = 2.0 * M_PI;
    const float two_pi      = static_cast<float>(kTwoPi);
    for (int m = 0; m < M; ++m) {
        const float a = X[m], ph = X[M + m], o = X[2 * M + m], f = frequencies_[m];
        // The ramp's ends, eq. 3, as the module computes them.
        const float base = two_pi * ph;
        const float rs = a * std::sin(base) + o, rc = a * std::cos(base) + o;
        for (int t = 0; t < T; ++t) {
            float* row = out + static_cast<size_t>(t) * C;
            float s, c;
            if (periodic[t]) {
                const float arg = two_pi * (f * k[t] + ph);
                s               = a * std::sin(arg) + o;
                c               = a * std::cos(arg) + o;
            } else {
                s = k[t] * rs;
                c = k[t] * rc;
            }
            if (sin_only_) {
                row[m] = s;
            } else {
                row[2 * m]     = s;
                row[2 * m + 1] = c;
            }
        }
    }
}

void PAEDecoder::conv(const Conv& c, const float* x, int T, float* y, std::vector<float>& col) {
    const int K = c.kernel, pad = K / 2, in = c.in;
    // Blocks of frames keep the im2col buffer in cache (256 frames x 5 x 256 channels = 1.3 MB).
    constexpr int kBlock = 256;
    col.resize(std::max(col.size(), static_cast<size_t>(std::min(T, kBlock)) * K * in));
    for (int t0 = 0; t0 < T; t0 += kBlock) {
        const int n = std::min(kBlock, T - t0);
        for (int t = 0; t < n; ++t)
            for (int j = 0; j < K; ++j) {
                const int src = std::clamp(t0 + t + j - pad, 0, T - 1);
                std::memcpy(&col[(static_cast<size_t>(t) * K + j) * in], x + static_cast<size_t>(src) * in,
                            in * sizeof(float));
            }
        float* dst = y + static_cast<size_t>(t0) * c.out;
        for (int t = 0; t < n; ++t)
            std::copy(c.bias.begin(), c.bias.end(), dst + static_cast<size_t>(t) * c.out);
        gemm_abt(col.data(), c.weight.data(), dst, n, c.out, K * in, 1.0f);
    }
}

void PAEDecoder::decode_signal(const float* s, int T, float* out) const {
    // One im2col buffer for all layers: a fresh 1.3 MB per layer costs its page faults every time.
    std::vector<float> a, b, col;
    const float* x = s;
    for (size_t i = 0; i < layers_.size(); ++i) {
        const bool last = i + 1 == layers_.size();
        float* y        = out;
        if (!last) {
            auto& buf = i % 2 == 0 ? a : b;
            buf.resize(static_cast<size_t>(T) * layers_[i].out);
            y = buf.data();
        }
        conv(layers_[i], x, T, y, col);
        if (!last) elu_inplace(y, static_cast<size_t>(T) * layers_[i].out);
        x = y;
    }
    const int D = feature_dim();
    for (int t = 0; t < T; ++t)
        for (int c = 0; c < D; ++c) {
            float& v = out[static_cast<size_t>(t) * D + c];
            v        = v * std_[c] + mean_[c];
        }
}

}  // namespace phasefusion::infer
