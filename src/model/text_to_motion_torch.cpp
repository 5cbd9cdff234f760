// TextToMotion's libtorch-only members (pf_model): the torch backend and the PhaseCodec accessor.
#include <nlohmann/json.hpp>

#include "io/bundle_file.h"
#include "model/text_to_motion_impl.h"
#include "model/torch_backend.h"
#include "phase/pae_model_file.h"
#include "phase/phase_codec.h"

namespace phasefusion::model {
namespace fs = std::filesystem;

TextToMotion TextToMotion::load_torch(const fs::path& model) {
    return from_backend(TorchBackend::load(model), model);
}

const phase::PhaseCodec& TextToMotion::codec() const {
    if (auto* t = dynamic_cast<const TorchBackend*>(impl_->backend.get())) return t->generator().codec();
    std::lock_guard lock(impl_->torch_mutex);
    if (!impl_->torch_codec) {
        const fs::path& model = impl_->info.path;
        std::shared_ptr<phase::PhaseCodec> codec;
        if (fs::is_directory(model)) {
            codec =
                std::make_shared<phase::PhaseCodec>(phase::PhaseCodec::load(model / phase::kPAEModelFile));
        } else {
            io::BundleReader r = io::BundleReader::open(model);
            const auto doc     = nlohmann::json::parse(r.json());
            codec              = std::make_shared<phase::PhaseCodec>(phase::PhaseCodec::from_file(
                             phase::load_pae_model_from(r, doc.at("pae").at("config").dump(), "pae.", "pae.", true),
                             model.string()));
        }
        impl_->torch_codec = codec;
    }
    return *static_cast<const phase::PhaseCodec*>(impl_->torch_codec.get());
}

}  // namespace phasefusion::model
