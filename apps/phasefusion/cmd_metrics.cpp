// `phasefusion metrics`: the Guo et al. 2022 text-to-motion metrics on stored arrays. A contract
// that an outside script checks: the cases file is laid out like ../shared/golden/metrics.json,
// and the output holds, per case name, that file's result keys with the values computed here.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.h"
#include "core/atomic_file.h"
#include "core/config_json.h"
#include "core/error.h"
#include "core/log.h"
#include "eval/text_motion_metrics.h"
#include "io/npy.h"

namespace phasefusion::cli {
namespace {

namespace fs = std::filesystem;
using Json   = nlohmann::ordered_json;  // keeps the cases in the file's order

enum class CaseKind { RPrecision, Fid, Diversity, Multimodality };

// One case of the file: where its inputs live and how to name its fields in errors
// ("CASES.json: diversity.runs[1].first_indices: ...").
struct Case {
    std::string file;  // the cases file, as given
    fs::path dir;      // inputs are relative to the cases file's folder
    std::string name;
    const Json& j;

    Where where(const std::string& field) const {
        return Where{file, 0, name + (field.empty() ? "" : "." + field)};
    }
};

struct Matrix {
    std::vector<size_t> shape;
    std::vector<float> values;  // row-major
};

const Json& required(const Case& c, const Json& parent, const std::string& key, const std::string& field) {
    PF_EXPECT_INPUT(parent.contains(key), c.where(field), "missing");
    return parent.at(key);
}

const Json& required_object(const Case& c, const Json& parent, const std::string& key,
                            const std::string& field) {
    const Json& v = required(c, parent, key, field);
    PF_EXPECT_INPUT(v.is_object(), c.where(field), "expected a JSON object, got {}", v.dump());
    return v;
}

// An optional positive count such as batch_size; `fallback` when absent.
size_t count_field(const Case& c, const std::string& key, size_t fallback) {
    if (!c.j.contains(key)) return fallback;
    const Json& v = c.j.at(key);
    PF_EXPECT_INPUT(json_fits<int>(v) && v.get<long>() >= 1, c.where(key),
                    "expected a positive integer, got {}", v.dump());
    return v.get<size_t>();
}

fs::path input_path(const Case& c, const Json& v, const std::string& field) {
    PF_EXPECT_INPUT(v.is_string() && !v.get<std::string>().empty(), c.where(field),
                    "expected the path of an .npy file (relative to the cases file's folder), got {}",
                    v.dump());
    return c.dir / v.get<std::string>();
}

io::NpyArray read_input(const Case& c, const fs::path& path, const std::string& field) {
    try {
        return io::read_npy(path);
    } catch (Error& e) {
        e.add_context(fmt::format("reading {} of {}", c.where(field).field, c.file));
        throw;
    }
}

// A float32 array of `ndim` dimensions, none empty. The metrics run in float32 as the reference
// does on the evaluator's float32 embeddings; other dtypes would not give the reference's numbers.
Matrix load_activations(const Case& c, const Json& inputs, const std::string& key, size_t ndim) {
    const std::string field = "inputs." + key;
    const fs::path path     = input_path(c, required(c, inputs, key, field), field);
    io::NpyArray a          = read_input(c, path, field);
    PF_EXPECT_INPUT(a.dtype == io::NpyDType::Float32, c.where(field),
                    "{} is not float32: the metrics follow the reference's float32 arithmetic on float32 "
                    "embeddings (cast the array with .astype(np.float32))",
                    path.string());
    PF_EXPECT_INPUT(a.shape.size() == ndim && a.size() > 0, c.where(field),
                    "{} has shape {}, expected {} non-empty axes", path.string(),
                    io::shape_to_string(a.shape), ndim);
    Matrix m{a.shape, std::vector<float>(a.values.begin(), a.values.end())};
    return m;
}

// An index set: inline integers or the path of an int64/int32 .npy vector.
std::vector<int64_t> load_indices(const Case& c, const Json& v, const std::string& field) {
    std::vector<int64_t> out;
    if (v.is_array()) {
        for (size_t i = 0; i < v.size(); ++i) {
            PF_EXPECT_INPUT(json_fits<int64_t>(v[i]), c.where(fmt::format("{}[{}]", field, i)),
                            "expected an integer index, got {}", v[i].dump());
            out.push_back(v[i].get<int64_t>());
        }
        return out;
    }
    const fs::path path = input_path(c, v, field);
    io::NpyArray a      = read_input(c, path, field);
    PF_EXPECT_INPUT(a.dtype == io::NpyDType::Int64 || a.dtype == io::NpyDType::Int32, c.where(field),
                    "{} holds no integers (int64 or int32 expected, as np.random.choice returns)",
                    path.string());
    PF_EXPECT_INPUT(a.shape.size() == 1, c.where(field), "{} has shape {}, expected a vector", path.string(),
                    io::shape_to_string(a.shape));
    for (double x : a.values) out.push_back(static_cast<int64_t>(x));
    return out;
}

// The first of `keys` that the run has: diversity runs store first_indices (npy), multimodality
// runs first_dices (inline); either spelling is read in either form.
std::vector<int64_t> run_indices(const Case& c, const Json& run, const std::string& run_field,
                                 std::initializer_list<const char*> keys) {
    for (const char* key : keys)
        if (run.contains(key)) return load_indices(c, run.at(key), run_field + "." + key);
    PF_FAIL_INPUT(c.where(run_field + "." + *keys.begin()),
                  "missing: give the index set that np.random.choice drew for this run (as {} or {})",
                  *keys.begin(), *(keys.begin() + 1));
}

std::optional<CaseKind> kind_of(const std::string& name, const Json& j) {
    if (j.contains("inputs") && j.at("inputs").is_object()) {
        const Json& in = j.at("inputs");
        if (in.contains("text_embeddings") || in.contains("motion_embeddings")) return CaseKind::RPrecision;
        if (in.contains("real_activations") || in.contains("generated_activations")) return CaseKind::Fid;
    }
    if (j.contains("mm_num_times")) return CaseKind::Multimodality;
    if (j.contains("diversity_times")) return CaseKind::Diversity;
    // No telling fields: the name decides, so that the error names what such a case lacks.
    if (name.rfind("rprecision", 0) == 0) return CaseKind::RPrecision;
    if (name.rfind("fid", 0) == 0) return CaseKind::Fid;
    if (name.rfind("multimodality", 0) == 0) return CaseKind::Multimodality;
    if (name.rfind("diversity", 0) == 0) return CaseKind::Diversity;
    return std::nullopt;
}

Json run_rprecision(const Case& c) {
    const Json& inputs  = required_object(c, c.j, "inputs", "inputs");
    const Matrix text   = load_activations(c, inputs, "text_embeddings", 2);
    const Matrix motion = load_activations(c, inputs, "motion_embeddings", 2);
    PF_EXPECT_INPUT(motion.shape == text.shape, c.where("inputs.motion_embeddings"),
                    "has shape {} but text_embeddings has {}: row i of each is a matching pair",
                    io::shape_to_string(motion.shape), io::shape_to_string(text.shape));
    const size_t batch_size = count_field(c, "batch_size", 32);
    const size_t top_k      = count_field(c, "top_k", 3);
    PF_EXPECT_INPUT(batch_size <= text.shape[0], c.where("batch_size"),
                    "{} is more than the {} rows: the partial batch is dropped, so no row would count",
                    batch_size, text.shape[0]);
    PF_EXPECT_INPUT(top_k <= batch_size, c.where("top_k"), "{} is more than batch_size {}", top_k,
                    batch_size);
    const eval::MatchingScore m =
        eval::matching_score(text.values, motion.values, text.shape[0], text.shape[1], batch_size, top_k);
    Json out;
    out["R_precision_top1_top2_top3"] = m.r_precision;
    out["MM_Dist_matching_score"]     = m.mm_dist;
    out["top_k_counts"]               = m.top_k_counts;
    return out;
}

Json run_fid(const Case& c) {
    const Json& inputs = required_object(c, c.j, "inputs", "inputs");
    const Matrix real  = load_activations(c, inputs, "real_activations", 2);
    const Matrix gen   = load_activations(c, inputs, "generated_activations", 2);
    PF_EXPECT_INPUT(gen.shape[1] == real.shape[1], c.where("inputs.generated_activations"),
                    "has {} columns but real_activations has {}", gen.shape[1], real.shape[1]);
    for (const auto& [m, key] :
         {std::pair{&real, "real_activations"}, std::pair{&gen, "generated_activations"}})
        PF_EXPECT_INPUT(m->shape[0] >= 2, c.where(std::string("inputs.") + key),
                        "has {} row: a covariance needs at least 2", m->shape[0]);
    const auto stats_real = eval::activation_statistics(real.values, real.shape[0], real.shape[1]);
    const auto stats_gen  = eval::activation_statistics(gen.values, gen.shape[0], gen.shape[1]);
    const eval::FrechetDistance f =
        eval::frechet_distance(stats_real, stats_gen);  // real first, as evaluate_fid
    Json out;
    out["FID"]                           = f.fid;
    out["diff_dot_diff"]                 = f.diff_dot_diff;
    out["trace_cov_real"]                = f.trace_cov1;
    out["trace_cov_gen"]                 = f.trace_cov2;
    out["trace_sqrtm_covmean_real_part"] = f.trace_sqrt_product;
    return out;
}

// Diversity and multimodality share the layout: activations, a count of draws and runs with their
// seed and index sets.
Json run_pairs(const Case& c, CaseKind kind) {
    const bool is_mm          = kind == CaseKind::Multimodality;
    const char* result_key    = is_mm ? "multimodality" : "diversity";
    const char* times_key     = is_mm ? "mm_num_times" : "diversity_times";
    const Json& inputs        = required_object(c, c.j, "inputs", "inputs");
    const Matrix x            = load_activations(c, inputs, "activations", is_mm ? 3 : 2);
    const size_t n_candidates = is_mm ? x.shape[1] : x.shape[0];  // what the indices pick from
    std::optional<size_t> times;
    if (c.j.contains(times_key)) {
        times = count_field(c, times_key, 1);
        // calculate_diversity asserts N > diversity_times, calculate_multimodality repeats > mm_num_times.
        PF_EXPECT_INPUT(*times < n_candidates, c.where(times_key),
                        "{} draws need more than that many {} (the reference asserts it), got {}", *times,
                        is_mm ? "repeats per text" : "activations", n_candidates);
    }
    const Json& runs = required(c, c.j, "runs", "runs");
    PF_EXPECT_INPUT(runs.is_array() && !runs.empty(), c.where("runs"), "expected a non-empty array of runs");
    Json out_runs = Json::array();
    for (size_t r = 0; r < runs.size(); ++r) {
        const std::string field = fmt::format("runs[{}]", r);
        const Json& run         = runs[r];
        PF_EXPECT_INPUT(run.is_object(), c.where(field), "expected a JSON object, got {}", run.dump());
        const auto first  = run_indices(c, run, field, {"first_indices", "first_dices"});
        const auto second = run_indices(c, run, field, {"second_indices", "second_dices"});
        PF_EXPECT_INPUT(!first.empty() && second.size() == first.size(), c.where(field),
                        "the two index sets have {} and {} entries: they must be the same, non-zero size",
                        first.size(), second.size());
        if (times)
            PF_EXPECT_INPUT(first.size() == *times, c.where(field), "has {} index pairs but {} is {}",
                            first.size(), times_key, *times);
        for (const auto* set : {&first, &second})
            for (size_t i = 0; i < set->size(); ++i)
                PF_EXPECT_INPUT(
                    (*set)[i] >= 0 && static_cast<size_t>((*set)[i]) < n_candidates,
                    c.where(fmt::format("{}.{}[{}]", field, set == &first ? "first" : "second", i)),
                    "index {} is outside [0, {})", (*set)[i], n_candidates);
        Json seed = nullptr;
        if (run.contains("np_random_seed")) {
            seed = run.at("np_random_seed");
            PF_EXPECT_INPUT(json_fits<int64_t>(seed), c.where(field + ".np_random_seed"),
                            "expected an integer, got {}", seed.dump());
        }
        const float value =
            is_mm ? eval::multimodality(x.values, x.shape[0], x.shape[1], x.shape[2], first, second)
                  : eval::diversity(x.values, x.shape[0], x.shape[1], first, second);
        int64_t n_equal = 0;
        for (size_t i = 0; i < first.size(); ++i) n_equal += first[i] == second[i] ? 1 : 0;
        Json o;
        o["np_random_seed"]        = seed;
        o[result_key]              = value;
        o["num_equal_index_pairs"] = n_equal;
        out_runs.push_back(std::move(o));
    }
    Json out;
    out["runs"] = std::move(out_runs);
    return out;
}

Json run_cases(const std::string& cases_file) {
    const Json doc = [&] {
        try {
            return Json::parse(read_file(cases_file));
        } catch (const Json::exception& e) {  // parse_error, and out_of_range for 1e999
            throw Error(ErrorKind::BadInput, Where{cases_file, 0, ""},
                        std::string("not valid JSON: ") + e.what());
        }
    }();
    PF_EXPECT_INPUT(doc.is_object(), (Where{cases_file, 0, ""}),
                    "expected a JSON object of cases (laid out like ../shared/golden/metrics.json)");
    const fs::path dir = fs::path(cases_file).parent_path();
    Json out           = Json::object();
    for (const auto& [name, j] : doc.items()) {
        if (name == "_meta") continue;
        const Case c{cases_file, dir, name, j};
        PF_EXPECT_INPUT(j.is_object(), c.where(""), "expected a JSON object describing the case, got {}",
                        j.dump());
        const std::optional<CaseKind> kind = kind_of(name, j);
        PF_EXPECT_INPUT(
            kind.has_value(), c.where(""),
            "cannot tell which metric this case is: name it rprecision*, fid*, diversity* or "
            "multimodality*, or give inputs.text_embeddings (R-precision), inputs.real_activations "
            "(FID), diversity_times or mm_num_times");
        log::debug("metrics", "case {}", name);
        switch (*kind) {
            case CaseKind::RPrecision:
                out[name] = run_rprecision(c);
                break;
            case CaseKind::Fid:
                out[name] = run_fid(c);
                break;
            case CaseKind::Diversity:
            case CaseKind::Multimodality:
                out[name] = run_pairs(c, *kind);
                break;
        }
    }
    PF_EXPECT_INPUT(!out.empty(), (Where{cases_file, 0, ""}), "holds no cases (only \"_meta\" or nothing)");
    return out;
}

}  // namespace

RunFn setup_metrics(CLI::App& app) {
    auto cases = std::make_shared<std::string>(), json = std::make_shared<std::string>();
    app.description(
        "Guo et al. 2022 text-to-motion metrics (R-precision, MM-Dist, FID, Diversity, MultiModality) on "
        "stored "
        "embeddings, computed as EricGuo5513/text-to-motion utils/metrics.py does, float32 arithmetic "
        "included.\n"
        "The cases file is a JSON object laid out like ../shared/golden/metrics.json: every top-level key "
        "but "
        "\"_meta\" is a case, its .npy inputs relative to the file's folder, and its kind told by its fields "
        "or "
        "name:\n"
        "  rprecision*:    inputs.text_embeddings, inputs.motion_embeddings [N, D]; batch_size (32), top_k "
        "(3)\n"
        "  fid*:           inputs.real_activations, inputs.generated_activations [N, D]\n"
        "  diversity*:     inputs.activations [N, D]; diversity_times; runs[] with first_indices, "
        "second_indices\n"
        "  multimodality*: inputs.activations [texts, repeats, D]; mm_num_times; runs[] with first_dices, "
        "second_dices\n"
        "Index sets are int arrays inline or .npy paths (the reference's np.random.choice draws; they are "
        "not "
        "redrawn here). The output has one object per case with R_precision_top1_top2_top3 and "
        "MM_Dist_matching_score, FID, or runs[] with np_random_seed and diversity / multimodality.");
    app.add_option("--cases", *cases, "The cases file (JSON, laid out like ../shared/golden/metrics.json)")
        ->required();
    app.add_option("--json", *json, "Write the results here, atomically (default: stdout)");
    return [cases, json]() {
        const std::string text = run_cases(*cases).dump(1) + "\n";
        if (json->empty()) {
            std::fputs(text.c_str(), stdout);
            return std::fflush(stdout) == 0 ? 0 : 1;
        }
        write_file_atomic(*json, text);
        return 0;
    };
}

}  // namespace phasefusion::cli
