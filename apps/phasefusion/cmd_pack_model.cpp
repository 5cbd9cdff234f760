#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "model/model_file.h"

namespace phasefusion::cli {

RunFn setup_pack_model(CLI::App& app) {
    auto o          = std::make_shared<model::PackOptions>();
    auto dir        = std::make_shared<std::string>();
    auto data       = std::make_shared<std::string>();
    auto out        = std::make_shared<std::string>();
    auto provenance = std::make_shared<std::string>();
    auto fp32       = std::make_shared<bool>(false);
    app.add_option("--model-dir", *dir, "Training folder with pae.pfb and diffusion.pfb")->required();
    app.add_option("--data", *data, "The dataset it was trained on (its train captions go into the file)");
    app.add_option("--out", *out, "Model file to write (one file: config, statistics, vocabulary, weights)")
        ->required();
    app.add_option("--name", o->name, "Model name, e.g. phasefusion-default")->required();
    app.add_option("--licence", o->licence, "Licence text of the model (from its data)")->required();
    app.add_option("--provenance", *provenance, "JSON file with how it was made (data, commands, time)");
    app.add_flag("--fp32", *fp32, "Keep weights in float32 (default: float16)");
    auto wv = std::make_shared<std::string>();
    app.add_option("--word-vectors", *wv, "Extend the vocabulary from this word-vector file (wink JSON)");
    app.add_option("--extra-words", o->extra_words, "At most this many words to add")->capture_default_str();
    app.add_option("--search-top", o->search_top, "Consider this many most frequent words of the file")
        ->capture_default_str();
    app.add_option("--extra-min-cosine", o->extra_min_cosine,
                   "Add a word only if its vector is this close (cosine) to a caption word's")
        ->capture_default_str()
        ->check(CLI::Range(-1.0, 1.0));
    return [o, dir, data, out, provenance, fp32, wv]() {
        o->word_vectors = *wv;
        o->model_dir    = *dir;
        o->data_dir     = *data;
        o->out          = *out;
        o->fp16         = !*fp32;
        if (!provenance->empty()) o->provenance_json = read_file(*provenance);
        auto s = model::pack_model(*o);
        std::fprintf(
            stderr,
            "pack-model: %s: %zu bytes; parameters: decoder %lld, denoiser %lld, text %lld, timing %lld; "
            "word vectors %lld values (%zu words added)\n",
            out->c_str(), s.file_bytes, s.decoder_parameters, s.denoiser_parameters, s.text_parameters,
            s.timing_parameters, s.word_vector_values, s.words_added);
        std::fprintf(stdout, "%s\n", out->c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
