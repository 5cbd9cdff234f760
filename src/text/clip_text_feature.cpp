#include "text/clip_text_feature.h"

#include <torch/torch.h>

#include "core/error.h"
#include "text/clip_text_encoder.h"

namespace phasefusion::text {

ClipTextFeature encode_text_with_clip(const std::filesystem::path& archive,
                                      const std::filesystem::path& vocab_gz, const std::string& caption) {
    ClipTextEncoderImpl encoder(archive, vocab_gz);
    torch::Tensor f;
    try {
        f = encoder.encode({caption})[0].to(torch::kCPU, torch::kFloat32).contiguous();  // [E]
    } catch (const c10::Error& e) {  // a libtorch fault: our error, without its backtrace
        throw Error(ErrorKind::Internal, Where{archive.string(), 0, ""},
                    std::string("libtorch: ") + e.what_without_backtrace());
    }
    ClipTextFeature out;
    out.dim              = encoder.dim();
    out.norm             = f.norm().item<double>();
    out.encoder_identity = encoder.encoder_identity();
    out.values.assign(f.data_ptr<float>(), f.data_ptr<float>() + f.numel());
    return out;
}

}  // namespace phasefusion::text
