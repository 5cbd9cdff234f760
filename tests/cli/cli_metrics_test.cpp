// `phasefusion metrics`: a contract that an outside script checks. On ../shared/golden/metrics.json
// the output must hold, per case, the golden result keys with values within the golden README's
// tolerances (FID and the rest rel 1e-5 here, R-precision exact, |FID| < 1e-8 for identical
// inputs); a malformed cases file is one error line naming the case and the field, exit 2, and no
// output file.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

using nlohmann::json;

const std::string kCases = "golden/metrics.json";

double rel_error(double got, double want) {
    return std::abs(got - want) / std::max(std::abs(want), 1e-300);
}

// A cases file in `dir` whose inputs point into ../shared/golden by absolute path.
std::string write_cases(const TempDir& dir, const json& cases) {
    const auto path = dir / "cases.json";
    write_bytes(path, cases.dump(1));
    return path.string();
}

std::string golden_input(const std::string& name) {
    return shared_path("golden/metrics/" + name).string();
}

TEST(CliMetrics, HelpShowsTheContractFlags) {
    const RunResult r = run({"metrics", "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.out.find("Usage: phasefusion metrics"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--cases"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--json"), std::string::npos) << r.out;
}

TEST(CliMetrics, GoldenCasesMatchTheReference) {
    ASSERT_TRUE(has_shared(kCases));
    TempDir dir;
    const auto out    = dir / "metrics.json";
    const RunResult r = run({"metrics", "--cases", shared_path(kCases).string(), "--json", out.string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(r.out.empty()) << "stdout must stay empty with --json: " << r.out;
    EXPECT_EQ(count_entries(dir.path()), 1u) << listing(dir.path());
    const json got  = json::parse(read_file(out));
    const json want = json::parse(read_file(shared_path(kCases)));
    size_t n_cases  = 0;
    for (const auto& [name, w] : want.items()) {
        if (name == "_meta") continue;
        ++n_cases;
        ASSERT_TRUE(got.contains(name)) << "no result for case " << name << ":\n" << got.dump(1);
        const json& g = got.at(name);
        if (w.contains("R_precision_top1_top2_top3")) {
            EXPECT_EQ(g.at("R_precision_top1_top2_top3"), w.at("R_precision_top1_top2_top3")) << name;
            EXPECT_LT(rel_error(g.at("MM_Dist_matching_score"), w.at("MM_Dist_matching_score")), 1e-5)
                << name;
        } else if (w.contains("FID")) {
            const double fid = g.at("FID"), fid_want = w.at("FID");
            if (name == "fid_identical")
                EXPECT_LT(std::abs(fid), 1e-8) << name;
            else
                EXPECT_LT(rel_error(fid, fid_want), 1e-5) << name << ": " << fid << " vs " << fid_want;
        } else {
            const char* key = w.contains("mm_num_times") ? "multimodality" : "diversity";
            ASSERT_EQ(g.at("runs").size(), w.at("runs").size()) << name;
            for (size_t i = 0; i < w.at("runs").size(); ++i) {
                const json &gr = g.at("runs")[i], &wr = w.at("runs")[i];
                EXPECT_EQ(gr.at("np_random_seed"), wr.at("np_random_seed")) << name << " run " << i;
                EXPECT_LT(rel_error(gr.at(key), wr.at(key)), 1e-5) << name << " run " << i;
            }
        }
    }
    EXPECT_EQ(n_cases, 7u);
    EXPECT_EQ(got.size(), n_cases) << "one result object per case, nothing else:\n" << got.dump(1);
}

TEST(CliMetrics, WithoutJsonPrintsTheResultsOnStdout) {
    ASSERT_TRUE(has_shared(kCases));
    TempDir dir;
    const json cases  = {{"_meta", {{"note", "one case"}}},
                         {"multimodality",
                          {{"inputs", {{"activations", golden_input("mm_activations.npy")}}},
                           {"mm_num_times", 10},
                           {"runs",
                            {{{"np_random_seed", 0},
                              {"first_dices", {2, 28, 13, 10, 26, 24, 27, 11, 17, 22}},
                              {"second_dices", {5, 16, 20, 6, 13, 8, 11, 12, 2, 25}}}}}}}};
    const RunResult r = run({"metrics", "--cases", write_cases(dir, cases)});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const json got = json::parse(r.out);
    EXPECT_LT(rel_error(got["multimodality"]["runs"][0]["multimodality"], 14.832391738891602), 1e-6) << r.out;
}

struct BadCase {
    std::string what;
    json cases;
    std::vector<std::string> needles;  // besides the cases file's path
};

TEST(CliMetrics, MalformedCasesNameTheCaseAndFieldAndExit2) {
    ASSERT_TRUE(has_shared(kCases));
    const std::string div          = golden_input("div_activations.npy");
    const json run0                = {{"np_random_seed", 0},
                                      {"first_indices", golden_input("div_first_idx_seed0.npy")},
                                      {"second_indices", golden_input("div_second_idx_seed0.npy")}};
    const std::vector<BadCase> bad = {
        {"an input is missing",
         {{"diversity", {{"inputs", json::object()}, {"diversity_times", 300}, {"runs", {run0}}}}},
         {"diversity.inputs.activations", "missing"}},
        {"the kind cannot be told", {{"mystery", {{"inputs", json::object()}}}}, {"mystery", "cannot tell"}},
        {"an index is out of range",
         {{"mm_case",
           {{"inputs", {{"activations", golden_input("mm_activations.npy")}}},
            {"mm_num_times", 2},
            {"runs", {{{"first_dices", {0, 30}}, {"second_dices", {1, 2}}}}}}}},
         {"mm_case.runs[0].first[1]", "outside [0, 30)"}},
        {"an index set is missing",
         {{"diversity", {{"inputs", {{"activations", div}}}, {"runs", {{{"first_indices", {1, 2}}}}}}}},
         {"diversity.runs[0].second_indices", "missing"}},
        {"the draw count disagrees with the indices",
         {{"diversity", {{"inputs", {{"activations", div}}}, {"diversity_times", 299}, {"runs", {run0}}}}},
         {"diversity.runs[0]", "diversity_times"}},
        {"too many draws for the activations (the reference asserts N > diversity_times)",
         {{"diversity", {{"inputs", {{"activations", div}}}, {"diversity_times", 1000}, {"runs", {run0}}}}},
         {"diversity.diversity_times"}},
        {"an input file does not exist",
         {{"fid_x", {{"inputs", {{"real_activations", "no_such.npy"}, {"generated_activations", div}}}}}},
         {"no_such.npy", "fid_x.inputs.real_activations"}},
        {"FID inputs of different widths",
         {{"fid_x",
           {{"inputs",
             {{"real_activations", golden_input("fid_near_singular_real.npy")},
              {"generated_activations", div}}}}}},
         {"fid_x.inputs.generated_activations", "columns"}},
        {"a batch larger than the rows",
         {{"rprecision_x",
           {{"inputs",
             {{"text_embeddings", golden_input("rp_text_emb.npy")},
              {"motion_embeddings", golden_input("rp_motion_emb.npy")}}},
            {"batch_size", 257}}}},
         {"rprecision_x.batch_size"}},
        {"a case that is not an object", {{"fid_x", 3}}, {"fid_x", "JSON object"}},
        {"only _meta", {{"_meta", json::object()}}, {"no cases"}},
    };
    for (const auto& c : bad) {
        TempDir dir;
        const std::string cases          = write_cases(dir, c.cases);
        const auto out                   = dir / "out.json";
        const RunResult r                = run({"metrics", "--cases", cases, "--json", out.string()});
        std::vector<std::string> needles = c.needles;
        needles.push_back(cases);
        EXPECT_TRUE(is_input_error(r, needles)) << c.what;
        EXPECT_TRUE(wrote_nothing(out, dir.path(), 1)) << c.what;
    }
}

TEST(CliMetrics, Float64ActivationsAreRefusedWithAReason) {
    TempDir dir;
    const auto npy = dir / "acts.npy";
    write_bytes(
        npy, npy_bytes("'descr': '<f8', 'fortran_order': False, 'shape': (3, 1), ", std::string(24, '\0')));
    const json cases = {
        {"fid_f64", {{"inputs", {{"real_activations", "acts.npy"}, {"generated_activations", "acts.npy"}}}}}};
    const RunResult r = run({"metrics", "--cases", write_cases(dir, cases)});
    EXPECT_TRUE(is_input_error(r, {"fid_f64.inputs.real_activations", "float32"}));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliMetrics, BrokenJsonAndMissingFileExit2) {
    TempDir dir;
    const auto broken = dir / "broken.json";
    write_bytes(broken, "{\"fid_x\": {\"inputs\": ");
    EXPECT_TRUE(
        is_input_error(run({"metrics", "--cases", broken.string()}), {broken.string(), "not valid JSON"}));
    const std::string missing = (dir / "missing.json").string();
    EXPECT_TRUE(is_input_error(run({"metrics", "--cases", missing}), {missing}));
    const RunResult no_flag = run({"metrics"});
    EXPECT_EQ(no_flag.exit_code, 2) << no_flag.describe();
    EXPECT_NE(no_flag.err.find("--cases"), std::string::npos) << no_flag.err;
}

}  // namespace
}  // namespace phasefusion::test
