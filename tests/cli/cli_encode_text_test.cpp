// `phasefusion encode-text`: a user's check that a CLIP archive loads (dim and norm, or the vector
// with --json), and its one-line errors, on the tiny archive of tests/fixtures/make_clip_fixture.py.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"
#include "unit/text_torch/clip_fixture.h"

namespace phasefusion::test {
namespace {

const std::string kVocab = "data/clip/bpe_simple_vocab_16e6.txt.gz";

TEST(CliEncodeText, HelpShowsTheFlags) {
    const RunResult r = run({"encode-text", "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    for (const char* flag : {"--clip", "--vocab", "--text", "--json"})
        EXPECT_NE(r.out.find(flag), std::string::npos) << flag << "\n" << r.out;
}

TEST(CliEncodeText, PrintsDimAndNormOrTheVector) {
    const auto dir = clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_tiny.pt"));
    ASSERT_TRUE(has_shared(kVocab));
    const std::vector<std::string> args = {"encode-text",
                                           "--clip",
                                           (dir / "clip_tiny.pt").string(),
                                           "--vocab",
                                           shared_path(kVocab).string(),
                                           "--text",
                                           "a person walks forward"};
    const RunResult plain               = run(args);
    ASSERT_EQ(plain.exit_code, 0) << plain.describe();
    double norm = 0;
    ASSERT_EQ(std::sscanf(plain.out.c_str(), "dim 96 norm %lf\n", &norm), 1) << plain.out;
    EXPECT_GT(norm, 0.1);

    auto with_json = args;
    with_json.push_back("--json");
    const RunResult r = run(with_json);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("dim"), 96);
    const auto feature = j.at("feature").get<std::vector<double>>();
    ASSERT_EQ(feature.size(), 96u);
    double sum = 0;
    for (double f : feature) sum += f * f;
    EXPECT_NEAR(std::sqrt(sum), j.at("norm").get<double>(), 1e-4);
    EXPECT_NEAR(j.at("norm").get<double>(), norm, 1e-5) << "the same caption gives the same feature";
}

TEST(CliEncodeText, BrokenOrMissingArchiveIsOneErrorLineAndExit2) {
    const auto dir = clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_bad_shape.pt"));
    ASSERT_TRUE(has_shared(kVocab));
    const std::string vocab = shared_path(kVocab).string();
    const RunResult bad     = run(
            {"encode-text", "--clip", (dir / "clip_bad_shape.pt").string(), "--vocab", vocab, "--text", "walk"});
    EXPECT_TRUE(
        is_input_error(bad, {"clip_bad_shape.pt", "entry ln_final.weight", "expected [128], got [130]"}));
    TempDir tmp;
    const RunResult missing =
        run({"encode-text", "--clip", (tmp / "ViT-B-32.pt").string(), "--vocab", vocab, "--text", "walk"});
    EXPECT_TRUE(is_input_error(missing, {"ViT-B-32.pt", "cannot open"}));
    const RunResult no_vocab = run({"encode-text", "--clip", (dir / "clip_tiny.pt").string(), "--vocab",
                                    (tmp / "vocab.txt.gz").string(), "--text", "walk"});
    EXPECT_TRUE(is_input_error(no_vocab, {"vocab.txt.gz"}));
    EXPECT_TRUE(is_input_error(run({"encode-text", "--vocab", vocab, "--text", "walk"}), {"--clip"}));
}

}  // namespace
}  // namespace phasefusion::test
