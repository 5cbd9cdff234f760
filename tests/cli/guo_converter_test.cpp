// scripts/convert_guo_evaluator.py end to end: tests/fixtures/guo_evaluator_reference.py builds a
// random-weight checkpoint with the official structure (finest.tar, glove/our_vab_*, Mean/Std) at
// a small config, plus inputs and reference embeddings from an independent Python implementation of
// golden README section 4; the converter turns it into an evaluator file; GuoEvaluator::load must
// then reproduce the references.
//
// Tolerance: 1e-4 absolute + 1e-4 relative against the float64 reference, on embeddings of size
// O(1) (|x| <= ~1.3 here). Our float32 run differs from the float64 one by float32 rounding carried
// through the GRU recurrences: the Python float32 run is 2e-7 from float64 at this config, and
// 9e-7 at the official sizes with random weights (1024 hidden, 49 steps). A wrong layout (gate order,
// transposed weight, a dropped LayerNorm affine) moves the embeddings by O(0.1), and a motion that is not
// zero padded past its end (the convolutions see 3 frames beyond it) by 5e-3 to 1e-2: both far
// outside the tolerance.
//
// Needs /usr/bin/python3 with torch and numpy (Debian: python3-torch; scripts/install-deps.sh); the
// test fails, never skips, without them. PF_PYTHON3 picks another interpreter.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "eval/guo_evaluator.h"
#include "io/npy.h"
#include "motion/feature_frames.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

constexpr double kAbsTolerance = 1e-4;
constexpr double kRelTolerance = 1e-4;

std::string python3() {
    if (const char* env = std::getenv("PF_PYTHON3"); env && *env) return env;
    return "/usr/bin/python3";
}

std::string quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct CommandResult {
    int exit_code = -1;           // -1: did not run or did not exit normally
    std::string command, output;  // output: stdout and stderr together
    std::string describe() const {
        return "`" + command + "` exited " + std::to_string(exit_code) + ", output:\n" + output;
    }
};

CommandResult run_command(const std::vector<std::string>& argv) {
    CommandResult r;
    for (const std::string& a : argv) r.command += (r.command.empty() ? "" : " ") + quoted(a);
    const std::string line = r.command + " 2>&1";
    if (FILE* pipe = popen(line.c_str(), "r")) {
        std::array<char, 4096> buffer{};
        for (size_t n; (n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
            r.output.append(buffer.data(), n);
        const int status = pclose(pipe);
        if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    }
    return r;
}

fs::path source(const std::string& relative) {
    return fs::path(PF_SOURCE_DIR) / relative;
}

CommandResult convert(const fs::path& ref, const fs::path& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {python3(),      source("scripts/convert_guo_evaluator.py").string(),
                                     "--checkpoint", (ref / "finest.tar").string(),
                                     "--glove-dir",  (ref / "glove").string(),
                                     "--mean",       (ref / "Mean.npy").string(),
                                     "--std",        (ref / "Std.npy").string(),
                                     "--out",        out.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return run_command(argv);
}

// One fixture for the whole suite: building it runs torch in Python (about 2 s).
class GuoConverter : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_                          = std::make_unique<TempDir>();
        const CommandResult has_torch = run_command({python3(), "-c", "import torch, numpy"});
        if (has_torch.exit_code != 0) {
            setup_error_ = "the converter and its reference need " + python3() +
                           " with torch and numpy (Debian package python3-torch; scripts/install-deps.sh "
                           "installs it; PF_PYTHON3 picks another interpreter): " +
                           has_torch.describe();
            return;
        }
        const CommandResult built =
            run_command({python3(), source("tests/fixtures/guo_evaluator_reference.py").string(), "build",
                         "--out", ref().string()});
        if (built.exit_code != 0) setup_error_ = "cannot build the reference checkpoint: " + built.describe();
    }
    static void TearDownTestSuite() { dir_.reset(); }
    void SetUp() override { ASSERT_TRUE(setup_error_.empty()) << setup_error_; }

    static fs::path ref() { return dir_->path() / "ref"; }
    static fs::path scratch() { return dir_->path(); }

    static inline std::unique_ptr<TempDir> dir_;
    static inline std::string setup_error_;
};

std::vector<std::string> read_lines(const fs::path& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    return lines;
}

motion::FeatureFrames read_features(const fs::path& path) {
    const io::NpyArray a = io::read_npy(path);
    EXPECT_EQ(a.shape.size(), 2u) << path;
    motion::FeatureFrames f(static_cast<int>(a.shape.at(0)), static_cast<int>(a.shape.at(1)));
    for (size_t i = 0; i < a.values.size(); ++i) f.values[i] = static_cast<float>(a.values[i]);
    return f;
}

// got [B, D] against the reference .npy [B, D]; names the first mismatch by input and component.
::testing::AssertionResult matches_reference(const torch::Tensor& got, const fs::path& reference,
                                             const std::vector<std::string>& inputs) {
    const io::NpyArray want = io::read_npy(reference);
    if (want.shape.size() != 2) return ::testing::AssertionFailure() << reference << " is not [B, D]";
    const auto b = static_cast<int64_t>(want.shape[0]), d = static_cast<int64_t>(want.shape[1]);
    if (got.dim() != 2 || got.size(0) != b || got.size(1) != d)
        return ::testing::AssertionFailure() << "expected [" << b << ", " << d << "], got " << got.sizes();
    const torch::Tensor g = got.to(torch::kFloat64).contiguous();
    const double* gp      = g.data_ptr<double>();
    double worst          = 0;
    for (int64_t i = 0; i < b; ++i)
        for (int64_t j = 0; j < d; ++j) {
            const double w = want.values[i * d + j], x = gp[i * d + j];
            worst = std::max(worst, std::abs(x - w));
            if (!(std::abs(x - w) <= kAbsTolerance + kRelTolerance * std::abs(w)))
                return ::testing::AssertionFailure()
                       << reference.filename() << ": input " << i << " (" << inputs.at(i) << "), component "
                       << j << ": " << x << " vs reference " << w;
        }
    std::ostringstream text;
    text << std::scientific << worst;
    ::testing::Test::RecordProperty(reference.stem().string() + "_max_abs_difference", text.str());
    return ::testing::AssertionSuccess();
}

TEST_F(GuoConverter, ConvertedFileReproducesTheReferenceEmbeddings) {
    const fs::path file           = scratch() / "evaluator.pfb";
    const CommandResult converted = convert(ref(), file);
    ASSERT_EQ(converted.exit_code, 0) << converted.describe();
    ASSERT_TRUE(fs::exists(file));

    // The Python side first: the file re-read as safetensors, every tensor bit-equal to the
    // checkpoint's, and embeddings from the file alone equal to the references.
    const CommandResult verified = run_command(
        {python3(), source("tests/fixtures/guo_evaluator_reference.py").string(), "verify", "--bundle",
         file.string(), "--dir", ref().string(), "--checkpoint", (ref() / "finest.tar").string()});
    ASSERT_EQ(verified.exit_code, 0) << verified.describe();

    const eval::GuoEvaluator ev = eval::GuoEvaluator::load(file);
    // Inferred from the shapes (the fixture's small sizes, not the official ones).
    const eval::GuoEvaluatorConfig& config = ev.config();
    EXPECT_EQ(config.dim_pose, 263);
    EXPECT_EQ(config.dim_word, 32);
    EXPECT_EQ(config.dim_text_hidden, 24);
    EXPECT_EQ(config.dim_motion_hidden, 40);
    EXPECT_EQ(config.dim_coemb_hidden, 16);
    EXPECT_EQ(config.dim_movement_enc_hidden, 28);
    EXPECT_EQ(config.dim_movement_latent, 20);
    ASSERT_GE(ev.vocabulary().size(), 3u);
    EXPECT_EQ(ev.vocabulary()[0], "unk");
    EXPECT_EQ(ev.vocabulary()[1], "sos");
    EXPECT_EQ(ev.vocabulary()[2], "eos");
    EXPECT_NE(ev.source().find("finest.tar (sha256 "), std::string::npos) << ev.source();

    const auto summary                      = nlohmann::json::parse(read_file(ref() / "reference.json"));
    const std::vector<std::string> captions = read_lines(ref() / "captions.txt");
    ASSERT_EQ(captions, summary.at("captions").get<std::vector<std::string>>());
    const torch::Tensor text = ev.embed_text(captions);  // [B, 16]
    EXPECT_TRUE(matches_reference(text, ref() / "text_f64.npy", captions));

    std::vector<motion::FeatureFrames> motions;
    std::vector<std::string> names;
    for (const auto& name : summary.at("motions")) {
        motions.push_back(read_features(ref() / "motions" / name.get<std::string>()));
        names.push_back(name.get<std::string>() + ", " + std::to_string(motions.back().n_frames) + " frames");
    }
    const torch::Tensor motion = ev.embed_motion(motions);  // [B, 16]
    EXPECT_TRUE(matches_reference(motion, ref() / "motion_f64.npy", names));
}

TEST_F(GuoConverter, WrongKindIsExit2NamingTheTensorAndWritesNothing) {
    const fs::path out_dir = scratch() / "kind";
    fs::create_directories(out_dir);
    const CommandResult r = convert(ref(), out_dir / "evaluator.pfb", {"--kind", "kit"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("convert_guo_evaluator: error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("movement_encoder.main.0.weight"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("dim_pose 251"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_EQ(count_entries(out_dir), 0u) << "no output and no temporary file";
}

TEST_F(GuoConverter, MissingVocabularyFileIsExit2NamingIt) {
    const fs::path broken = scratch() / "no_idx";
    fs::create_directories(broken);
    fs::copy(ref() / "glove", broken / "glove", fs::copy_options::recursive);
    fs::remove(broken / "glove" / "our_vab_idx.pkl");
    const CommandResult r =
        run_command({python3(), source("scripts/convert_guo_evaluator.py").string(), "--checkpoint",
                     (ref() / "finest.tar").string(), "--glove-dir", (broken / "glove").string(), "--mean",
                     (ref() / "Mean.npy").string(), "--std", (ref() / "Std.npy").string(), "--out",
                     (broken / "evaluator.pfb").string()});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.output.find("our_vab_idx.pkl: no such file"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(broken / "evaluator.pfb"));
}

}  // namespace
}  // namespace phasefusion::test
