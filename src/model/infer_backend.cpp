#include "model/infer_backend.h"

#include "infer/compute_threads.h"
#include "infer/dense_ops.h"

namespace phasefusion::model {

std::unique_ptr<InferBackend> InferBackend::load(const std::filesystem::path& model) {
    return std::make_unique<InferBackend>(infer::InferModel::load(model));
}

void InferBackend::set_threads(int n) const {
    infer::set_blas_threads(n);
    if (n > 0) infer::ComputeThreads::set_count(n);
}

std::vector<float> InferBackend::text_feature(const std::string& text) const {
    return model_.text_feature(text);
}

GenerationBackend::Timing InferBackend::predict_timing(const std::string& text) const {
    const auto t = model_.predict_timing(model_.text_feature(text));
    return {t.period, t.lead_in, t.lead_out};
}

std::vector<float> InferBackend::sample_phase_params(const std::string& text, const std::vector<float>& pose,
                                                     const infer::SamplingOptions& o) const {
    return model_.sample_phase_params(model_.text_feature(text), pose, o);
}

std::vector<float> InferBackend::signal(const std::vector<float>& X, const std::vector<float>& k,
                                        const std::vector<uint8_t>& periodic, int G, int T) const {
    const int C = signal_channels();
    std::vector<float> out(static_cast<size_t>(G) * T * C);
    for (int g = 0; g < G; ++g)
        model_.decoder().signal(X.data(), k.data() + static_cast<size_t>(g) * T,
                                periodic.data() + static_cast<size_t>(g) * T, T,
                                out.data() + static_cast<size_t>(g) * T * C);
    return out;
}

std::vector<float> InferBackend::decode_signal(const std::vector<float>& s, int G, int T) const {
    const int C = signal_channels(), D = feature_dim();
    std::vector<float> out(static_cast<size_t>(G) * T * D);
    for (int g = 0; g < G; ++g)
        model_.decoder().decode_signal(s.data() + static_cast<size_t>(g) * T * C, T,
                                       out.data() + static_cast<size_t>(g) * T * D);
    return out;
}

}  // namespace phasefusion::model
