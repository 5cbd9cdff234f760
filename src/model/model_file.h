#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace phasefusion::io {
class BundleReader;
}

namespace phasefusion::model {

// The model file: everything text-to-motion generation reads, in one bundle (io/bundle_file.h):
//   JSON {"kind": "phasefusion-model", "format_version": 1, "name", "licence", "fps", "skeleton",
//         "provenance": {data, commands, steps, seconds, val_loss, ...}, "captions": [...],
//         "pae": {"config"}, "diffusion": {the diffusion.pfb document}}
//   pae.stats.motion_mean/std [D] F32, pae.decoder.* and pae.frequencies (the PAE decoder only:
//   generation never runs the encoder), diffusion.stats.* F32, diffusion.text.vocabulary U8,
//   diffusion.denoiser.* / diffusion.text.* / diffusion.timing.* (F16 when packed with fp16).
// Torch-free: packing and describing a model only move entries between bundles.
constexpr const char* kModelKind  = "phasefusion-model";
constexpr int kModelFormatVersion = 1;

struct PackOptions {
    std::filesystem::path model_dir;  // pae.pfb + diffusion.pfb
    std::filesystem::path data_dir;   // the training dataset: its train captions go into the file
    std::filesystem::path out;
    std::string name, licence;
    std::string provenance_json = "{}";  // merged into "provenance" beside the trainers' records
    bool fp16                   = true;  // weights in half precision (statistics stay F32)
    // Vocabulary extension: the word vectors are frozen, so a word added to the table after
    // training reads exactly as it would have if it had been there all along. Up to extra_words
    // words of the search_top most frequent ones in word_vectors whose vector lies within
    // extra_min_cosine of some caption word's are appended, most frequent first: motion verbs are
    // rare in GloVe's corpus ("strolls" ranks 53,604th) but close to the captions' ("walks").
    std::filesystem::path word_vectors;  // empty: no extension
    size_t extra_words      = 0;
    size_t search_top       = 200000;
    double extra_min_cosine = 0.5;
};

struct PackSummary {
    size_t file_bytes            = 0;
    size_t words_added           = 0;
    long long decoder_parameters = 0, denoiser_parameters = 0, text_parameters = 0, timing_parameters = 0,
              word_vector_values = 0;
};

PackSummary pack_model(const PackOptions& options);

// What `info` prints and every output's provenance names, without loading a weight.
struct ModelInfo {
    std::filesystem::path path;
    std::string name, licence, digest;  // digest: SHA-256 of the file
    int format_version = 0;
    double fps         = 20;
    std::string doc_json;  // the whole JSON document
    std::vector<std::string> captions;
    std::vector<std::string> vocabulary;  // the text encoder's words (<pad>, <unk> left out)
    size_t file_bytes = 0;
};

// BadInput naming the file and field for another kind of file or another format version.
ModelInfo read_model_info(const std::filesystem::path& file);
// The same from a bundle already in memory (generation reads the file once); `digest` is the
// SHA-256 of its bytes, which the reader does not keep.
ModelInfo read_model_info(const io::BundleReader& bundle, const std::filesystem::path& file,
                          std::string digest);
// Whether the file is a bundle of kind phasefusion-model (false for anything else, never throws).
bool is_model_file(const std::filesystem::path& file);

// The bundled default model: $PHASEFUSION_MODEL, else models/phasefusion-default.pfb beside the
// executable's folder (build/phasefusion -> models/), else the source tree's models/.
std::filesystem::path default_model_path();

}  // namespace phasefusion::model
