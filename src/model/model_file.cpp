#include "model/model_file.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_set>

#include "core/error.h"
#include "core/sha256.h"
#include "data/dataset_dir.h"
#include "io/bundle_file.h"
#include "text/word_vectors.h"
#include "text/word_vocabulary.h"

namespace phasefusion::model {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json parse_doc(const io::BundleReader& r) {
    try {
        return json::parse(r.json());
    } catch (const json::exception& e) {
        PF_FAIL_INPUT((Where{r.source(), 0, "header"}), "bad JSON document: {}", e.what());
    }
}

long long n_values(const io::BundleReader::TensorView& t) {
    long long n = 1;
    for (auto d : t.shape) n *= d;
    return n;
}

// Copies one F32 entry, in half precision when asked.
void copy_entry(const io::BundleReader& r, const std::string& from, io::BundleWriter& w,
                const std::string& to, bool fp16) {
    auto t = r.tensor(from);
    if (t.dtype == io::BundleDType::U8) {
        w.add_bytes(to, r.bytes(from));
        return;
    }
    std::vector<float> v = r.f32(from, std::vector<int64_t>(t.shape.size(), -1));
    if (fp16)
        w.add_f16(to, t.shape, v);
    else
        w.add_f32(to, t.shape, v);
}

struct Extension {
    std::string vocabulary;    // the serialized, extended vocabulary
    std::vector<float> table;  // [V', dim]
    std::vector<int64_t> shape;
    size_t added = 0;
};

Extension extend_vocabulary(const io::BundleReader& diff, const std::vector<std::string>& captions,
                            const PackOptions& o) {
    Extension e;
    e.vocabulary = diff.bytes("text.vocabulary");
    auto t       = diff.tensor("text.word_vectors");
    PF_EXPECT_INPUT(t.shape.size() == 2, (Where{diff.source(), 0, "entry text.word_vectors"}),
                    "expected [V, dim]");
    e.shape        = t.shape;
    e.table        = diff.f32("text.word_vectors", {-1, -1});
    const auto dim = static_cast<size_t>(t.shape[1]);
    auto vocab     = text::WordVocabulary::parse(e.vocabulary, diff.source());
    std::unordered_set<std::string> have;
    for (int i = 0; i < vocab.size(); ++i) have.insert(vocab.word(i));
    // The captions' words, as the encoder splits them, with their rows.
    std::vector<const float*> anchors;
    std::unordered_set<std::string> seen;
    for (const auto& c : captions)
        for (const auto& w : text::WordVocabulary::split_words(c)) {
            const int id = vocab.encode(w, 1).front();
            if (id >= 2 && seen.insert(w).second) anchors.push_back(&e.table[static_cast<size_t>(id) * dim]);
        }
    PF_EXPECT_INPUT(!anchors.empty(), (Where{"", 0, "--data"}),
                    "no caption word has a vector; pass the training data");
    auto norm = [&](const float* v) {
        double s = 0;
        for (size_t k = 0; k < dim; ++k) s += static_cast<double>(v[k]) * v[k];
        return std::sqrt(s);
    };
    std::vector<double> anchor_norms;
    for (const float* a : anchors) anchor_norms.push_back(norm(a));
    text::WordVectors wv = text::read_wink_word_vectors(o.word_vectors, o.search_top, {});
    PF_EXPECT_INPUT(static_cast<size_t>(wv.dim) == dim, (Where{o.word_vectors.string(), 0, "dimensions"}),
                    "{} dimensions, the model's word vectors have {}", wv.dim, dim);
    for (size_t i = 0; i < wv.words.size() && e.added < o.extra_words; ++i) {
        if (have.count(wv.words[i])) continue;
        const float* v  = wv.row(i);
        const double nv = norm(v);
        double best     = -1;
        for (size_t a = 0; a < anchors.size() && best < o.extra_min_cosine; ++a) {
            double dot = 0;
            for (size_t k = 0; k < dim; ++k) dot += static_cast<double>(v[k]) * anchors[a][k];
            best = std::max(best, dot / (nv * anchor_norms[a] + 1e-12));
        }
        if (best < o.extra_min_cosine) continue;
        e.vocabulary += "\n" + wv.words[i];
        e.table.insert(e.table.end(), v, v + dim);
        ++e.added;
    }
    e.shape[0] += static_cast<int64_t>(e.added);
    return e;
}

bool is_decoder_entry(const std::string& name) {  // as phase::is_pae_decoder_entry, without torch
    return name.rfind("decoder", 0) == 0 || name == "frequencies";
}

}  // namespace

PackSummary pack_model(const PackOptions& o) {
    const fs::path pae_path = o.model_dir / "pae.pfb", diff_path = o.model_dir / "diffusion.pfb";
    for (const auto& p : {pae_path, diff_path})
        PF_EXPECT_INPUT(fs::exists(p), (Where{p.string(), 0, ""}),
                        "missing; train the PAE and the diffusion model first");
    PF_EXPECT_INPUT(!o.name.empty(), (Where{"", 0, "--name"}), "the model needs a name");
    PF_EXPECT_INPUT(!o.licence.empty(), (Where{"", 0, "--licence"}), "the model needs a licence");
    io::BundleReader pae = io::BundleReader::open(pae_path), diff = io::BundleReader::open(diff_path);
    const json pae_doc = parse_doc(pae), diff_doc = parse_doc(diff);
    PF_EXPECT_INPUT(pae_doc.value("kind", "") == "pae", (Where{pae_path.string(), 0, "kind"}),
                    "not a PAE model file");
    PF_EXPECT_INPUT(diff_doc.value("kind", "") == "diffusion", (Where{diff_path.string(), 0, "kind"}),
                    "not a diffusion model file");

    std::vector<std::string> captions;
    if (!o.data_dir.empty()) {
        data::DatasetDir dir(o.data_dir);
        std::set<std::string> seen;
        for (const auto& id : dir.split_ids("train"))
            if (fs::exists(dir.texts_path(id)))
                for (const auto& c : dir.read_captions(id))
                    if (seen.insert(c.text).second) captions.push_back(c.text);
    }

    PackSummary s;
    io::BundleWriter w;
    json provenance                  = json::parse(o.provenance_json);
    provenance["pae_training"]       = pae_doc.value("training", json::object());
    json diffusion                   = diff_doc;
    provenance["diffusion_training"] = diffusion.value("training", json::object());
    diffusion.erase("training");
    // The trainers' logs are kept (the validation curve), their absolute paths too: they say where
    // the model came from on the machine that trained it.
    json doc = {{"kind", kModelKind},
                {"format_version", kModelFormatVersion},
                {"name", o.name},
                {"licence", o.licence},
                {"fps", 20.0},
                {"skeleton", "t2m"},
                {"precision", o.fp16 ? "f16 weights, f32 statistics" : "f32"},
                {"provenance", provenance},
                {"captions", captions},
                {"pae", {{"config", pae_doc["config"]}}},
                {"diffusion", diffusion}};
    w.set_json(doc.dump());
    for (const auto& name : pae.names()) {
        if (name.rfind("stats.", 0) == 0) {
            copy_entry(pae, name, w, "pae." + name, false);
        } else if (name.rfind("pae.", 0) == 0 && is_decoder_entry(name.substr(4))) {
            copy_entry(pae, name, w, name, o.fp16 && name != "pae.frequencies");
            s.decoder_parameters += n_values(pae.tensor(name));
        }
    }
    const bool extend = !o.word_vectors.empty() && o.extra_words > 0;
    PF_EXPECT_INPUT(
        !extend || diff.has("text.word_vectors"), (Where{diff_path.string(), 0, "text.word_vectors"}),
        "this model learned its word embeddings; only a model with frozen word vectors can be extended");
    Extension ext;
    if (extend) {
        ext                         = extend_vocabulary(diff, captions, o);
        s.words_added               = ext.added;
        doc["vocabulary_extension"] = {{"words_added", ext.added},
                                       {"source", o.word_vectors.filename().string()},
                                       {"search_top", o.search_top},
                                       {"min_cosine_to_a_caption_word", o.extra_min_cosine}};
        w.set_json(doc.dump());
    }
    for (const auto& name : diff.names()) {
        if (name.rfind("optimizer.", 0) == 0) continue;
        if (extend && name == "text.vocabulary") {
            w.add_bytes("diffusion." + name, ext.vocabulary);
            continue;
        }
        if (extend && name == "text.word_vectors") {
            if (o.fp16)
                w.add_f16("diffusion." + name, ext.shape, ext.table);
            else
                w.add_f32("diffusion." + name, ext.shape, ext.table);
            s.word_vector_values += static_cast<long long>(ext.table.size());
            continue;
        }
        const bool stats = name.rfind("stats.", 0) == 0;
        copy_entry(diff, name, w, "diffusion." + name, o.fp16 && !stats);
        if (diff.tensor(name).dtype == io::BundleDType::U8 || stats) continue;
        const long long n = n_values(diff.tensor(name));
        if (name.rfind("denoiser.", 0) == 0)
            s.denoiser_parameters += n;
        else if (name == "text.word_vectors")
            s.word_vector_values += n;
        else if (name.rfind("text.", 0) == 0)
            s.text_parameters += n;
        else if (name.rfind("timing.", 0) == 0)
            s.timing_parameters += n;
    }
    w.write(o.out);
    s.file_bytes = static_cast<size_t>(fs::file_size(o.out));
    return s;
}

ModelInfo read_model_info(const fs::path& file) {
    const io::BundleReader r = io::BundleReader::open(file);
    return read_model_info(r, file, sha256_hex(r.file_bytes()));
}

ModelInfo read_model_info(const io::BundleReader& r, const fs::path& file, std::string digest) {
    const json doc = parse_doc(r);
    PF_EXPECT_INPUT(doc.value("kind", "") == kModelKind, (Where{file.string(), 0, "kind"}),
                    "not a PhaseFusion model file (kind '{}')", doc.value("kind", ""));
    PF_EXPECT_INPUT(doc.contains("format_version") && doc["format_version"].is_number_integer(),
                    (Where{file.string(), 0, "format_version"}), "missing");
    const int version = doc["format_version"].get<int>();
    PF_EXPECT_INPUT(version == kModelFormatVersion, (Where{file.string(), 0, "format_version"}),
                    "version {}, this program reads version {}; use the phasefusion that wrote it", version,
                    kModelFormatVersion);
    ModelInfo m;
    m.path           = file;
    m.format_version = version;
    m.name           = doc.value("name", "");
    m.licence        = doc.value("licence", "");
    m.fps            = doc.value("fps", 20.0);
    m.doc_json       = doc.dump();
    if (doc.contains("captions") && doc["captions"].is_array())
        for (const auto& c : doc["captions"])
            if (c.is_string()) m.captions.push_back(c.get<std::string>());
    if (r.has("diffusion.text.vocabulary")) {
        const std::string v = r.bytes("diffusion.text.vocabulary");
        // One allocation for the ~30k words instead of doubling (each growth copies and touches new
        // pages).
        const auto n_lines = static_cast<size_t>(std::count(v.begin(), v.end(), '\n')) + 1;
        m.vocabulary.reserve(n_lines > 2 ? n_lines - 2 : 0);
        size_t pos = 0, line = 0;
        while (pos <= v.size()) {
            size_t end = v.find('\n', pos);
            if (end == std::string::npos) end = v.size();
            if (line++ >= 2) m.vocabulary.push_back(v.substr(pos, end - pos));
            pos = end + 1;
        }
    }
    m.file_bytes = static_cast<size_t>(fs::file_size(file));
    m.digest     = std::move(digest);
    return m;
}

bool is_model_file(const fs::path& file) {
    try {
        if (!fs::is_regular_file(file)) return false;
        io::BundleReader r = io::BundleReader::open(file);
        return json::parse(r.json()).value("kind", "") == kModelKind;
    } catch (...) {
        return false;
    }
}

fs::path default_model_path() {
    if (const char* env = std::getenv("PHASEFUSION_MODEL"); env && *env) return env;
    const char* kFile = "phasefusion-default.pfb";
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        for (const fs::path& dir : {exe.parent_path().parent_path() / "models", exe.parent_path() / "models",
                                    exe.parent_path().parent_path() / "share" / "phasefusion" / "models"})
            if (fs::exists(dir / kFile)) return dir / kFile;
    }
    return fs::path(PF_SOURCE_DIR) / "models" / kFile;
}

}  // namespace phasefusion::model
