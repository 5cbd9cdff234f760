// The native CLIP text tower against torch's own encode_text on a tiny archive with OpenAI's
// structure (tests/fixtures/make_clip_fixture.py), and the loader's errors.
#include "text/clip_text_model.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "clip_fixture.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion::text {
namespace {

constexpr double kTolerance = 1e-4;  // fp32 on both sides; only the summation order differs

struct Expected {
    ClipTextConfig config;
    torch::Tensor ids;       // [N, 77] int64
    torch::Tensor features;  // [N, E] float32
};

Expected read_expected(const std::filesystem::path& dir) {
    const auto j = nlohmann::json::parse(read_file(dir / "expected.json"));
    Expected e;
    e.config.width          = j.at("width");
    e.config.n_layers       = j.at("layers");
    e.config.n_heads        = j.at("heads");
    e.config.embed_dim      = j.at("embed_dim");
    e.config.context_length = j.at("context_length");
    e.config.vocab_size     = j.at("vocab_size");
    std::vector<int64_t> ids;
    std::vector<float> features;
    for (const auto& row : j.at("rows")) {
        for (int64_t id : row.at("ids")) ids.push_back(id);
        for (float f : row.at("features")) features.push_back(f);
    }
    const auto n = static_cast<int64_t>(j.at("rows").size());
    e.ids        = torch::tensor(ids, torch::kLong).reshape({n, e.config.context_length});
    e.features   = torch::tensor(features, torch::kFloat32).reshape({n, e.config.embed_dim});
    return e;
}

// The loader's error for `archive`, or "" if it loaded.
std::string load_error(const std::filesystem::path& archive, ErrorKind want_kind) {
    try {
        load_clip_text_model(archive);
    } catch (const Error& e) {
        EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(want_kind)) << e.what();
        return e.what();
    }
    return "";
}

TEST(ClipTextModel, MatchesTorchEncodeTextOnTheFixture) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "expected.json"));
    const Expected want     = read_expected(dir);
    ClipTextModel model     = load_clip_text_model(dir / "clip_tiny.pt");
    const ClipTextConfig& c = model->config();
    EXPECT_EQ(c.width, want.config.width);
    EXPECT_EQ(c.n_layers, want.config.n_layers);
    EXPECT_EQ(c.n_heads, want.config.n_heads);
    EXPECT_EQ(c.embed_dim, want.config.embed_dim);
    EXPECT_EQ(c.context_length, want.config.context_length);
    EXPECT_EQ(c.vocab_size, want.config.vocab_size);
    for (const auto& p : model->parameters()) {
        EXPECT_EQ(p.scalar_type(), torch::kFloat32);
        EXPECT_FALSE(p.requires_grad());
    }

    const torch::Tensor got = model->forward(want.ids);
    ASSERT_EQ(got.sizes(), want.features.sizes());
    const double max_abs = (got - want.features).abs().max().item<double>();
    RecordProperty("max_abs_diff", std::to_string(max_abs));
    std::printf("max |C++ - python encode_text| = %.3g over %lld rows\n", max_abs,
                static_cast<long long>(got.size(0)));
    EXPECT_LT(max_abs, kTolerance);
    // Features of this size are far from zero, so a tiny difference is not a vacuous pass.
    EXPECT_GT(want.features.abs().max().item<double>(), 0.1);
}

TEST(ClipTextModel, RowsAreIndependentOfTheBatch) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "expected.json"));
    const Expected want     = read_expected(dir);
    ClipTextModel model     = load_clip_text_model(dir / "clip_tiny.pt");
    const torch::Tensor all = model->forward(want.ids);
    for (int64_t i = 0; i < want.ids.size(0); ++i) {
        const torch::Tensor one = model->forward(want.ids.slice(0, i, i + 1));
        EXPECT_LT((one[0] - all[i]).abs().max().item<double>(), 1e-5) << "row " << i;
    }
}

TEST(ClipTextModel, WrongShapeEntryIsNamed) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_bad_shape.pt"));
    const std::string what = load_error(dir / "clip_bad_shape.pt", ErrorKind::BadInput);
    EXPECT_NE(what.find("clip_bad_shape.pt"), std::string::npos) << what;
    EXPECT_NE(what.find("entry ln_final.weight: expected [128], got [130]"), std::string::npos) << what;
}

TEST(ClipTextModel, MissingEntryIsNamed) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_missing_entry.pt"));
    const std::string what = load_error(dir / "clip_missing_entry.pt", ErrorKind::BadInput);
    EXPECT_NE(what.find("entry text_projection: missing"), std::string::npos) << what;
}

TEST(ClipTextModel, MissingFileAndNonArchiveAreClearErrors) {
    test::TempDir tmp;
    EXPECT_NE(load_error(tmp / "nope.pt", ErrorKind::Io).find("nope.pt: cannot open"), std::string::npos);
    write_file_atomic(tmp / "junk.pt", "this is not a zip archive");
    const std::string what = load_error(tmp / "junk.pt", ErrorKind::BadInput);
    EXPECT_NE(what.find("junk.pt: not a TorchScript archive"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "no libtorch backtrace in the message: " << what;
}

TEST(ClipTextModel, RejectsIdsOfTheWrongShapeOrRange) {
    ClipTextConfig config;
    config.width = 64, config.n_layers = 1, config.n_heads = 1, config.context_length = 8;
    config.vocab_size = 10, config.embed_dim = 4;
    ClipTextModel model(config);
    EXPECT_EQ(model->forward(torch::zeros({2, 8}, torch::kLong)).sizes(), (std::vector<int64_t>{2, 4}));
    EXPECT_THROW(model->forward(torch::zeros({2, 7}, torch::kLong)), Error);
    EXPECT_THROW(model->forward(torch::zeros({2, 8}, torch::kInt)), Error);
    EXPECT_THROW(model->forward(torch::full({1, 8}, 10, torch::kLong)), Error);
    EXPECT_THROW(model->forward(torch::full({1, 8}, -1, torch::kLong)), Error);
}

TEST(ClipTextModel, ParameterNamesAreCLIPStateDictNames) {
    ClipTextConfig config;
    config.width = 64, config.n_layers = 2, config.n_heads = 1, config.context_length = 8;
    config.vocab_size = 10, config.embed_dim = 4;
    ClipTextModel model(config);
    const auto params  = model->named_parameters();
    const auto entries = clip_text_entries(config);
    ASSERT_EQ(params.size(), entries.size());
    for (const auto& e : entries) {
        ASSERT_TRUE(params.contains(e.name)) << e.name;
        EXPECT_EQ(params[e.name].sizes(), c10::IntArrayRef(e.shape)) << e.name;
    }
    EXPECT_TRUE(params.contains("transformer.resblocks.1.mlp.c_proj.weight"));
}

TEST(ClipTextModel, DigestFollowsTheWeights) {
    ClipTextConfig config;
    config.width = 64, config.n_layers = 1, config.n_heads = 1, config.context_length = 8;
    config.vocab_size = 10, config.embed_dim = 4;
    ClipTextModel a(config), b(config);
    EXPECT_EQ(a->weights_digest(), b->weights_digest());
    torch::NoGradGuard no_grad;
    b->named_parameters()["transformer.resblocks.0.ln_2.bias"][3].fill_(1e-3);
    EXPECT_NE(a->weights_digest(), b->weights_digest());
}

}  // namespace
}  // namespace phasefusion::text
