#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "command.h"
#include "text/clip_text_feature.h"

namespace phasefusion::cli {

// Lets users check that their CLIP archive loads and what it gives for a caption.
RunFn setup_encode_text(CLI::App& app) {
    struct Options {
        std::string clip, vocab, text;
        bool json = false;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--clip", o->clip, "OpenAI's CLIP TorchScript archive (e.g. ViT-B-32.pt)")
        ->envname("PHASEFUSION_CLIP")
        ->required();
    app.add_option("--vocab", o->vocab, "CLIP's BPE merges, bpe_simple_vocab_16e6.txt.gz from openai/CLIP")
        ->envname("PHASEFUSION_CLIP_VOCAB")
        ->required();
    app.add_option("--text", o->text, "The caption to encode (UTF-8)")->required();
    app.add_flag("--json", o->json,
                 "Print a JSON object with dim, norm, the encoder identity and the feature vector");
    return [o]() {
        const text::ClipTextFeature f = text::encode_text_with_clip(o->clip, o->vocab, o->text);
        std::string out;
        if (o->json) {
            const nlohmann::json j = {{"text", o->text},
                                      {"dim", f.dim},
                                      {"norm", f.norm},
                                      {"encoder", f.encoder_identity},
                                      {"feature", f.values}};
            out                    = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
        } else {
            out = fmt::format("dim {} norm {:.6f}\n", f.dim, f.norm);
        }
        std::fwrite(out.data(), 1, out.size(), stdout);
        return std::fflush(stdout) == 0 ? 0 : 1;
    };
}

}  // namespace phasefusion::cli
