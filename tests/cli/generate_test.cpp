// generate, pack-model and info on a model file, end to end on a tiny model trained in the test
// (word vectors from a fixture file, timing head, mirrored clips): outputs by extension with their
// provenance, the same seed giving the same bytes, a packed fp32 file giving exactly what its
// training folder gives, fp16 within a stated tolerance, and clean failures.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "io/npy.h"
#include "support/temp_dir.h"
#include "train_fixture.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A word-vector file in the npm package's layout: 4-d vectors, "walks" and "ambles" close together.
fs::path write_vectors(const TempDir& dir) {
    const std::string text = R"({"precision":8,"dimensions":4,"size":7,"words":[],"vectors":{
        "a":[0.1,0.0,0.2,0.0,0.3,0],"person":[0.5,0.1,0.0,0.2,0.6,1],"walks":[1.0,0.9,0.0,0.1,1.4,2],
        "ambles":[0.95,0.92,0.05,0.1,1.3,3],"runs":[0.0,0.1,1.0,0.9,1.4,4],"the":[0.2,0.2,0.2,0.2,0.4,5],
        "jogs":[0.05,0.1,0.95,0.9,1.3,6]},"unkVector":[0,0,0,0]})";
    write_file_atomic(dir / "vectors.json", text);
    return dir / "vectors.json";
}

class Generate : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir_   = new TempDir();
        model_ = diffusion_model_dir(*dir_, "m");
        json c = {{"d_model", 32},        {"n_layers", 1},        {"n_heads", 2},          {"ff_dim", 64},
                  {"text_dim", 16},       {"text_layers", 1},     {"text_heads", 2},       {"text_ff_dim", 32},
                  {"diffusion_steps", 100}, {"batch_size", 4},    {"motion_rows", 2},      {"steps", 12},
                  {"warmup_steps", 2},    {"checkpoint_every", 50}, {"validate_every", 6}, {"threads", 1},
                  {"text_word_dim", 4},   {"text_word_vectors", write_vectors(*dir_).string()},
                  {"text_vocab_top", 3},  {"timing_head", true},  {"mirror", true}};
        write_file_atomic(*dir_ / "gen.json", c.dump());
        auto t = run(train_diffusion_args(model_, *dir_ / "gen.json"), 300);
        ASSERT_EQ(t.exit_code, 0) << t.describe();
        for (const auto& [name, extra] : {std::pair<std::string, std::string>{"m16.pfb", ""}, {"m32.pfb", "--fp32"},
                                          {"ext.pfb", "--word-vectors"}}) {
            std::vector<std::string> a = {"pack-model", "--model-dir", model_.string(), "--data",
                                          tiny_dataset().string(), "--out", (*dir_ / name).string(),
                                          "--name", "tiny", "--licence", "CC BY-NC 4.0 (test)"};
            if (!extra.empty()) a.push_back(extra);
            if (extra == "--word-vectors")
                a.insert(a.end(), {(*dir_ / "vectors.json").string(), "--extra-words", "10", "--extra-min-cosine",
                                   "0.99"});
            auto p = run(a, 120);
            ASSERT_EQ(p.exit_code, 0) << p.describe();
        }
    }
    static void TearDownTestSuite() { delete dir_; }

    static RunResult generate(const std::vector<std::string>& extra, const fs::path& model = *dir_ / "m16.pfb") {
        std::vector<std::string> a = {"generate", "a person walks", "--model", model.string(), "--steps", "4",
                                      "--threads", "1", "--no-progress"};
        a.insert(a.end(), extra.begin(), extra.end());
        return run(a, 120);
    }
    static fs::path out(const std::string& name) { return *dir_ / "out" / name; }

    static TempDir* dir_;
    static fs::path model_;
};
TempDir* Generate::dir_ = nullptr;
fs::path Generate::model_;

TEST_F(Generate, WritesEachFormatWithProvenance) {
    fs::create_directories(*dir_ / "out");
    auto b = generate({"--frames", "45", "--seed", "3", "-o", out("w.bvh").string()});
    ASSERT_EQ(b.exit_code, 0) << b.describe();
    const std::string bvh = read_file(out("w.bvh"));
    EXPECT_EQ(bvh.rfind("HIERARCHY", 0), 0u);
    EXPECT_NE(bvh.find("Frames: 45"), std::string::npos);
    EXPECT_NE(bvh.find("Frame Time: 0.05"), std::string::npos);
    auto side = json::parse(read_file(out("w.bvh.json")));
    EXPECT_EQ(side["request"]["text"], "a person walks");
    EXPECT_EQ(side["request"]["seed"].get<int>(), 3);
    EXPECT_EQ(side["request"]["frames"].get<int>(), 45);
    EXPECT_EQ(side["model"]["name"], "tiny");
    EXPECT_EQ(side["model"]["sha256"].get<std::string>().size(), 64u);
    EXPECT_FALSE(side["program"]["version"].get<std::string>().empty());
    EXPECT_GE(side["timing"]["predicted"]["period"].get<double>(), 1.0);

    auto n = generate({"--seconds", "2", "-o", out("w.npy").string(), "--joints", out("j.npy").string()});
    ASSERT_EQ(n.exit_code, 0) << n.describe();
    EXPECT_EQ(io::read_npy(out("w.npy")).shape, (std::vector<size_t>{40, 263}));
    EXPECT_EQ(io::read_npy(out("j.npy")).shape, (std::vector<size_t>{40, 22, 3}));
    EXPECT_TRUE(fs::exists(out("w.npy.json")));

    auto j = generate({"--frames", "1", "-o", out("one.json").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto m = json::parse(read_file(out("one.json")));
    EXPECT_EQ(m["format"], "phasefusion-motion");
    EXPECT_EQ(m["n_frames"].get<int>(), 1);
    EXPECT_EQ(m["joints"].size(), 1u);
    EXPECT_EQ(m["joints"][0].size(), 22u);
    EXPECT_EQ(m["skeleton"]["parents"].size(), 22u);
    EXPECT_EQ(m["segments"][0]["text"], "a person walks");
    EXPECT_EQ(m["provenance"]["model"]["name"], "tiny");
}

TEST_F(Generate, SameSeedSameBytesAndSamplesAreTheFollowingSeeds) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(generate({"--frames", "30", "--seed", "5", "-o", out("a.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "--seed", "5", "-o", out("b.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "--seed", "6", "-o", out("c.bvh").string()}).exit_code, 0);
    EXPECT_EQ(read_file(out("a.bvh")), read_file(out("b.bvh")));
    EXPECT_NE(read_file(out("a.bvh")), read_file(out("c.bvh")));
    auto s = generate({"--frames", "30", "--seed", "5", "--samples", "2", "-o", out("s.bvh").string()});
    ASSERT_EQ(s.exit_code, 0) << s.describe();
    EXPECT_EQ(read_file(out("s.1.bvh")), read_file(out("a.bvh")));
    EXPECT_EQ(read_file(out("s.2.bvh")), read_file(out("c.bvh")));
    EXPECT_FALSE(fs::exists(out("s.bvh")));
}

TEST_F(Generate, PackedFp32IsTheTrainingFolderAndFp16StaysClose) {
    fs::create_directories(*dir_ / "out");
    ASSERT_EQ(generate({"--frames", "60", "-o", out("dir.npy").string(), "--joints", out("dir_j.npy").string()},
                       model_)
                  .exit_code,
              0);
    ASSERT_EQ(generate({"--frames", "60", "-o", out("p32.npy").string(), "--joints", out("p32_j.npy").string()},
                       *dir_ / "m32.pfb")
                  .exit_code,
              0);
    ASSERT_EQ(generate({"--frames", "60", "-o", out("p16.npy").string(), "--joints", out("p16_j.npy").string()},
                       *dir_ / "m16.pfb")
                  .exit_code,
              0);
    // Same weights, same computation: bit for bit.
    EXPECT_EQ(read_file(out("dir.npy")), read_file(out("p32.npy")));
    // Half-precision weights: joints within 2 cm of the float32 model's (a tiny random-ish model
    // amplifies weight rounding more than the default model, whose difference docs/ report).
    auto a = io::read_npy(out("p32_j.npy")), b = io::read_npy(out("p16_j.npy"));
    ASSERT_EQ(a.shape, b.shape);
    double worst = 0;
    for (size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
    EXPECT_LT(worst, 0.02);
    EXPECT_LT(fs::file_size(*dir_ / "m16.pfb"), fs::file_size(*dir_ / "m32.pfb"));
}

TEST_F(Generate, InfoPrintsLicenceVocabularyAndCaptions) {
    auto h = run({"info", (*dir_ / "m16.pfb").string()});
    ASSERT_EQ(h.exit_code, 0) << h.describe();
    EXPECT_NE(h.out.find("CC BY-NC 4.0 (test)"), std::string::npos) << h.out;
    auto j = run({"info", "--json", (*dir_ / "m16.pfb").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto doc = json::parse(j.out);
    EXPECT_EQ(doc["kind"], "model");
    EXPECT_EQ(doc["licence"], "CC BY-NC 4.0 (test)");
    EXPECT_FALSE(doc["captions"].empty());
    const auto& v = doc["vocabulary"];
    // Caption words plus the 3 most frequent vector words (text_vocab_top) beyond them.
    EXPECT_NE(std::find(v.begin(), v.end(), "walks"), v.end());
    EXPECT_NE(std::find(v.begin(), v.end(), "a"), v.end());
    EXPECT_EQ(std::find(v.begin(), v.end(), "ambles"), v.end()) << "beyond text_vocab_top, in no caption";
}

// Words appended after training read through the same frozen vectors and projection: "ambles"
// (cosine 0.9987 to "walks" in the fixture, the only word that close to a caption word) joins, and
// a prompt of known words generates exactly what the unextended model generates.
TEST_F(Generate, VocabularyExtensionAddsNearWordsAndChangesNothingElse) {
    fs::create_directories(*dir_ / "out");
    auto j = run({"info", "--json", (*dir_ / "ext.pfb").string()});
    ASSERT_EQ(j.exit_code, 0) << j.describe();
    auto ext = json::parse(j.out)["vocabulary"];
    auto base = json::parse(run({"info", "--json", (*dir_ / "m16.pfb").string()}).out)["vocabulary"];
    ASSERT_EQ(ext.size(), base.size() + 1);
    EXPECT_EQ(ext.back(), "ambles");
    ASSERT_EQ(generate({"--frames", "30", "-o", out("base.bvh").string()}).exit_code, 0);
    ASSERT_EQ(generate({"--frames", "30", "-o", out("ext.bvh").string()}, *dir_ / "ext.pfb").exit_code, 0);
    EXPECT_EQ(read_file(out("base.bvh")), read_file(out("ext.bvh")));
    auto r = run({"generate", "a person ambles", "--model", (*dir_ / "ext.pfb").string(), "--steps", "2", "--frames",
                  "5", "--no-progress", "-o", out("amble.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.err.find("does not know"), std::string::npos) << r.err;
}

TEST_F(Generate, UnknownWordsAreNamedOnStderr) {
    fs::create_directories(*dir_ / "out");
    auto r = run({"generate", "a person zorbles", "--model", (*dir_ / "m16.pfb").string(), "--steps", "2",
                  "--frames", "5", "--no-progress", "-o", out("u.bvh").string()});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.err.find("zorbles"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("person,"), std::string::npos) << "known words are not listed: " << r.err;
}

TEST_F(Generate, BadRequestsExitTwoAndWriteNothing) {
    fs::create_directories(*dir_ / "bad");
    const auto bad = *dir_ / "bad";
    EXPECT_TRUE(is_input_error(generate({"-o", (bad / "x.mp4").string()}), {"x.mp4", ".bvh"}));
    EXPECT_EQ(generate({"--seconds", "0", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_EQ(generate({"--frames", "0", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_EQ(generate({"--frames", "10", "--seconds", "1", "-o", (bad / "x.bvh").string()}).exit_code, 2);
    EXPECT_TRUE(is_input_error(generate({"-o", (bad / "x.bvh").string()}, bad / "missing.pfb"), {"missing.pfb"}));
    // A model file of another format version: the field is named.
    {
        io::BundleReader r = io::BundleReader::open(*dir_ / "m32.pfb");
        json doc           = json::parse(r.json());
        doc["format_version"] = 99;
        io::BundleWriter w;
        w.set_json(doc.dump());
        for (const auto& name : r.names()) {
            auto t = r.tensor(name);
            w.add(name, t.dtype, t.shape, t.data.data(), t.data.size());
        }
        w.write(bad / "v99.pfb");
    }
    auto v = generate({"-o", (bad / "x.bvh").string()}, bad / "v99.pfb");
    EXPECT_TRUE(is_input_error(v, {"v99.pfb", "format_version", "99"}));
    EXPECT_TRUE(wrote_nothing(bad / "x.bvh", bad, 1)) << listing(bad);
}

}  // namespace
}  // namespace phasefusion::test
