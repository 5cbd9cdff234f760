#include "eval/guo_evaluator.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/bundle_file.h"
#include "support/temp_dir.h"

namespace phasefusion::eval {
namespace {

using Shape = std::vector<int64_t>;

GuoEvaluatorConfig tiny_config() {
    GuoEvaluatorConfig c;
    c.dim_pose                = 12;
    c.dim_word                = 6;
    c.dim_text_hidden         = 5;
    c.dim_motion_hidden       = 7;
    c.dim_coemb_hidden        = 4;
    c.dim_movement_enc_hidden = 6;
    c.dim_movement_latent     = 5;
    c.max_text_len            = 20;
    c.max_motion_length       = 40;
    return c;
}

std::vector<std::string> tiny_vocabulary() {
    return {"unk", "sos", "eos", "a", "person", "walk", "forward", "the", "left", "jump", "slowly", "arm"};
}

GuoEvaluator tiny_evaluator(uint64_t seed = 3) {
    const auto c = tiny_config();
    std::vector<float> mean(c.dim_pose), std(c.dim_pose);
    for (int i = 0; i < c.dim_pose; ++i) {
        mean[i] = 0.1f * static_cast<float>(i);
        std[i]  = 0.5f + 0.05f * static_cast<float>(i);
    }
    return GuoEvaluator::create(c, tiny_vocabulary(), {}, mean, std, seed);
}

motion::FeatureFrames random_clip(int n_frames, int dim, uint64_t seed) {
    auto gen = at::detail::createCPUGenerator(seed);
    auto t   = at::randn({n_frames, dim}, gen, torch::TensorOptions().dtype(torch::kFloat));
    motion::FeatureFrames f(n_frames, dim);
    std::copy(t.data_ptr<float>(), t.data_ptr<float>() + t.numel(), f.values.begin());
    return f;
}

// Names and shapes of golden README section 4, in state_dict order.
std::vector<std::pair<std::string, Shape>> reference_entries(int dim_pose) {
    std::vector<std::pair<std::string, Shape>> e;
    auto gru = [&](const std::string& p, int64_t in, int64_t h) {
        for (std::string suffix : {"", "_reverse"}) {
            e.push_back({p + "gru.weight_ih_l0" + suffix, {3 * h, in}});
            e.push_back({p + "gru.weight_hh_l0" + suffix, {3 * h, h}});
            e.push_back({p + "gru.bias_ih_l0" + suffix, {3 * h}});
            e.push_back({p + "gru.bias_hh_l0" + suffix, {3 * h}});
        }
    };
    auto out_net = [&](const std::string& p, int64_t h, int64_t out) {
        e.push_back({p + "output_net.0.weight", {h, 2 * h}});
        e.push_back({p + "output_net.0.bias", {h}});
        e.push_back({p + "output_net.1.weight", {h}});
        e.push_back({p + "output_net.1.bias", {h}});
        e.push_back({p + "output_net.3.weight", {out, h}});
        e.push_back({p + "output_net.3.bias", {out}});
    };
    e.push_back({"text_encoder.hidden", {2, 1, 512}});
    e.push_back({"text_encoder.pos_emb.weight", {300, 15}});
    e.push_back({"text_encoder.pos_emb.bias", {300}});
    e.push_back({"text_encoder.input_emb.weight", {512, 300}});
    e.push_back({"text_encoder.input_emb.bias", {512}});
    gru("text_encoder.", 512, 512);
    out_net("text_encoder.", 512, 512);
    e.push_back({"motion_encoder.hidden", {2, 1, 1024}});
    e.push_back({"motion_encoder.input_emb.weight", {1024, 512}});
    e.push_back({"motion_encoder.input_emb.bias", {1024}});
    gru("motion_encoder.", 1024, 1024);
    out_net("motion_encoder.", 1024, 512);
    e.push_back({"movement_encoder.main.0.weight", {512, dim_pose - 4, 4}});
    e.push_back({"movement_encoder.main.0.bias", {512}});
    e.push_back({"movement_encoder.main.3.weight", {512, 512, 4}});
    e.push_back({"movement_encoder.main.3.bias", {512}});
    e.push_back({"movement_encoder.out_net.weight", {512, 512}});
    e.push_back({"movement_encoder.out_net.bias", {512}});
    return e;
}

void expect_reference_layout(int dim_pose) {
    GuoEvaluatorConfig c;
    c.dim_pose = dim_pose;
    auto e     = GuoEvaluator::create(c, {"unk", "sos", "eos", "walk"}, {}, {}, {}, 0);
    auto names = e.named_tensors();
    auto want  = reference_entries(dim_pose);
    want.push_back({"word_vectors", {4, 300}});
    want.push_back({"mean", {dim_pose}});
    want.push_back({"std", {dim_pose}});
    ASSERT_EQ(names.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
        EXPECT_EQ(names[i].first, want[i].first) << i;
        EXPECT_EQ(names[i].second.sizes().vec(), want[i].second) << want[i].first;
        EXPECT_EQ(names[i].second.scalar_type(), torch::kFloat) << want[i].first;
    }
}

TEST(GuoEvaluator, StateNamesAndShapesT2M) {
    expect_reference_layout(263);
}
TEST(GuoEvaluator, StateNamesAndShapesKIT) {
    expect_reference_layout(251);
}

TEST(GuoEvaluator, DefaultsAreTheOfficialHyperparameters) {
    GuoEvaluatorConfig c;
    EXPECT_EQ(c.dim_pose, 263);
    EXPECT_EQ(c.dim_word, 300);
    EXPECT_EQ(c.dim_pos_ohot, 15);
    EXPECT_EQ(c.dim_text_hidden, 512);
    EXPECT_EQ(c.dim_motion_hidden, 1024);
    EXPECT_EQ(c.dim_coemb_hidden, 512);
    EXPECT_EQ(c.dim_movement_enc_hidden, 512);
    EXPECT_EQ(c.dim_movement_latent, 512);
    EXPECT_EQ(c.unit_length, 4);
    EXPECT_EQ(c.max_text_len, 20);
    EXPECT_EQ(c.max_motion_length, 196);
}

TEST(GuoEvaluator, ConfigJSONIsStrict) {
    auto c = tiny_config();
    auto d = GuoEvaluatorConfig::from_json(c.to_json(), "t");
    EXPECT_EQ(d.to_json(), c.to_json());
    EXPECT_EQ(GuoEvaluatorConfig::from_json("{\"dim_pose\": 251}", "t").dim_pose, 251);
    for (const char* bad : {"{\"dim_poses\": 263}", "{\"dim_pose\": 263.5}", "{\"dim_pose\": \"263\"}",
                            "{\"unit_length\": 2}", "{\"dim_pos_ohot\": 14}", "[1]", "{\"dim_pose\": 4}"}) {
        try {
            (void)GuoEvaluatorConfig::from_json(bad, "t");
            ADD_FAILURE() << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput) << bad;
        }
    }
}

TEST(GuoEvaluator, POSCategories) {
    EXPECT_EQ(guo_pos_category("walk", "VERB"), GuoPOS::ActVIP);
    EXPECT_EQ(static_cast<int>(GuoPOS::ActVIP), 12);
    EXPECT_EQ(guo_pos_category("left", "ADV"), GuoPOS::LocVIP);
    EXPECT_EQ(static_cast<int>(GuoPOS::LocVIP), 9);
    EXPECT_EQ(guo_pos_category("the", "DET"), GuoPOS::DET);
    EXPECT_EQ(static_cast<int>(GuoPOS::DET), 2);
    EXPECT_EQ(guo_pos_category("xyz", "FOO"), GuoPOS::OTHER);
    EXPECT_EQ(static_cast<int>(GuoPOS::OTHER), 14);
    EXPECT_EQ(guo_pos_category("arm", "NOUN"), GuoPOS::BodyVIP);
    EXPECT_EQ(guo_pos_category("slowly", "ADV"), GuoPOS::DescVIP);
    EXPECT_EQ(guo_pos_category("chair", "NOUN"), GuoPOS::ObjVIP);
    EXPECT_EQ(guo_pos_category("person", "NOUN"), GuoPOS::NOUN);
    EXPECT_EQ(guo_pos_category("person", "PROPN"), GuoPOS::OTHER);
    EXPECT_EQ(split_tagged_token("walk/VERB"), (std::pair<std::string, std::string>{"walk", "VERB"}));
    EXPECT_EQ(split_tagged_token("walk"), (std::pair<std::string, std::string>{"walk", "OTHER"}));

    // Through the evaluator: sos/eos are OTHER, an unknown word is unk/OTHER whatever its tag.
    auto e  = tiny_evaluator();
    auto in = e.text_input("walk/VERB left/ADV the/DET xyz/FOO arm/VERB zzz/VERB");
    EXPECT_EQ(in.pos_index, (std::vector<int>{14, 12, 9, 2, 14, 10, 14, 14}));
    ASSERT_EQ(in.pos.sizes().vec(), (Shape{8, 15}));
    EXPECT_TRUE(torch::equal(in.pos.sum(1), torch::ones({8})));
    EXPECT_EQ(in.pos[1][12].item<float>(), 1.0f);
    // Word rows: "xyz" and "zzz" take the unk vector; "sos" its own.
    EXPECT_TRUE(torch::equal(in.words[4], e.word_vectors()[0]));
    EXPECT_TRUE(torch::equal(in.words[0], e.word_vectors()[1]));
    EXPECT_TRUE(torch::equal(in.words[7], e.word_vectors()[2]));
}

TEST(GuoEvaluator, CaptionIsCutToMaxTextLen) {
    auto e = tiny_evaluator();
    std::string caption;
    for (int i = 0; i < 30; ++i) {
        if (i > 0) caption += ' ';
        caption += i == 19 ? "left/ADV" : "a/DET";
    }
    auto in = e.text_input(caption);
    EXPECT_EQ(in.words.size(0), 22);
    EXPECT_EQ(in.pos_index[20], 9);   // token 19 (the 20th) is kept
    EXPECT_EQ(in.pos_index[21], 14);  // then eos
}

// ---- a hand-written double-precision reference --------------------------------------------

using Vec = std::vector<double>;
using Mat = std::vector<Vec>;

Mat to_mat(const torch::Tensor& t) {
    auto d = t.detach().to(torch::kDouble).contiguous();
    Mat m(static_cast<size_t>(d.size(0)), Vec(static_cast<size_t>(d.size(1))));
    auto a = d.accessor<double, 2>();
    for (size_t i = 0; i < m.size(); ++i)
        for (size_t j = 0; j < m[i].size(); ++j)
            m[i][j] = a[static_cast<int64_t>(i)][static_cast<int64_t>(j)];
    return m;
}
Vec to_vec(const torch::Tensor& t) {
    auto d = t.detach().to(torch::kDouble).contiguous().reshape({-1});
    return Vec(d.data_ptr<double>(), d.data_ptr<double>() + d.numel());
}
Vec affine(const Mat& w, const Vec& b, const Vec& x) {
    Vec y = b;
    for (size_t i = 0; i < w.size(); ++i)
        for (size_t j = 0; j < x.size(); ++j) y[i] += w[i][j] * x[j];
    return y;
}
double sigmoid(double v) {
    return 1.0 / (1.0 + std::exp(-v));
}

// PyTorch's GRU cell: rows [0:H] reset, [H:2H] update, [2H:3H] new gate.
Vec gru_cell(const Mat& w_ih, const Vec& b_ih, const Mat& w_hh, const Vec& b_hh, const Vec& x, const Vec& h) {
    const size_t H = h.size();
    Vec gi = affine(w_ih, b_ih, x), gh = affine(w_hh, b_hh, h), out(H);
    for (size_t k = 0; k < H; ++k) {
        const double r = sigmoid(gi[k] + gh[k]);
        const double z = sigmoid(gi[H + k] + gh[H + k]);
        const double n = std::tanh(gi[2 * H + k] + r * gh[2 * H + k]);
        out[k]         = (1 - z) * n + z * h[k];
    }
    return out;
}

// input_emb, BiGRU from `hidden`, cat(h_fwd, h_bwd), output_net; xs the inputs of one sequence.
template <class Encoder>
Vec reference_bigru_co(Encoder& enc, const std::vector<Vec>& xs) {
    auto params = enc->named_parameters();
    auto P      = [&](const std::string& n) { return params[n]; };
    Mat emb_w   = to_mat(P("input_emb.weight"));
    Vec emb_b   = to_vec(P("input_emb.bias"));
    std::vector<Vec> e;
    for (const auto& x : xs) e.push_back(affine(emb_w, emb_b, x));
    auto hidden = P("hidden");  // [2, 1, H]
    Vec h_f = to_vec(hidden[0][0]), h_b = to_vec(hidden[1][0]);
    for (size_t t = 0; t < e.size(); ++t)
        h_f = gru_cell(to_mat(P("gru.weight_ih_l0")), to_vec(P("gru.bias_ih_l0")),
                       to_mat(P("gru.weight_hh_l0")), to_vec(P("gru.bias_hh_l0")), e[t], h_f);
    for (size_t t = e.size(); t-- > 0;)
        h_b = gru_cell(to_mat(P("gru.weight_ih_l0_reverse")), to_vec(P("gru.bias_ih_l0_reverse")),
                       to_mat(P("gru.weight_hh_l0_reverse")), to_vec(P("gru.bias_hh_l0_reverse")), e[t], h_b);
    Vec cat = h_f;
    cat.insert(cat.end(), h_b.begin(), h_b.end());
    Vec y       = affine(to_mat(P("output_net.0.weight")), to_vec(P("output_net.0.bias")), cat);
    double mean = 0, var = 0;
    for (double v : y) mean += v;
    mean /= static_cast<double>(y.size());
    for (double v : y) var += (v - mean) * (v - mean);
    var /= static_cast<double>(y.size());
    Vec g = to_vec(P("output_net.1.weight")), b = to_vec(P("output_net.1.bias"));
    for (size_t k = 0; k < y.size(); ++k) {
        y[k] = (y[k] - mean) / std::sqrt(var + 1e-5) * g[k] + b[k];
        y[k] = y[k] > 0 ? y[k] : 0.2 * y[k];
    }
    return affine(to_mat(P("output_net.3.weight")), to_vec(P("output_net.3.bias")), y);
}

TEST(GuoEvaluator, TextEmbeddingMatchesHandWrittenBiGRU) {
    auto e                                  = tiny_evaluator();
    const std::vector<std::string> captions = {"a/DET person/NOUN walk/VERB forward/ADV",
                                               "the/DET person/NOUN jump/VERB left/ADV slowly/ADV xyz/X",
                                               "walk/VERB"};
    auto got                                = e.embed_text(captions);  // [3, 4]
    ASSERT_EQ(got.sizes().vec(), (Shape{3, 4}));
    auto& text  = e.text_encoder();
    auto params = text->named_parameters();
    Mat pos_w   = to_mat(params["pos_emb.weight"]);
    Vec pos_b   = to_vec(params["pos_emb.bias"]);
    for (size_t i = 0; i < captions.size(); ++i) {
        auto in = e.text_input(captions[i]);
        std::vector<Vec> xs;
        for (int64_t t = 0; t < in.words.size(0); ++t) {
            Vec x = to_vec(in.words[t]), p = affine(pos_w, pos_b, to_vec(in.pos[t]));
            for (size_t k = 0; k < x.size(); ++k) x[k] += p[k];
            xs.push_back(x);
        }
        Vec want = reference_bigru_co(text, xs);
        for (size_t k = 0; k < want.size(); ++k)
            EXPECT_NEAR(got[static_cast<int64_t>(i)][static_cast<int64_t>(k)].item<double>(), want[k], 2e-5)
                << i << " " << k;
    }
}

TEST(GuoEvaluator, MotionEmbeddingMatchesHandWrittenBiGRU) {
    auto e                                   = tiny_evaluator();
    std::vector<motion::FeatureFrames> clips = {random_clip(17, 12, 1), random_clip(33, 12, 2)};
    auto got                                 = e.embed_motion(clips);  // [2, 4]
    auto in                                  = e.motion_input(clips);
    EXPECT_EQ(in.lengths[0].item<int64_t>(), 16);
    EXPECT_EQ(in.lengths[1].item<int64_t>(), 32);
    torch::Tensor movements;
    {
        torch::NoGradGuard g;
        movements = e.movement_encoder()->forward(in.motions);  // [2, 10, 5]
    }
    ASSERT_EQ(movements.sizes().vec(), (Shape{2, 10, 5}));
    auto& enc = e.motion_encoder();
    for (int64_t i = 0; i < 2; ++i) {
        std::vector<Vec> xs;
        for (int64_t t = 0; t < in.lengths[i].item<int64_t>() / 4; ++t) xs.push_back(to_vec(movements[i][t]));
        Vec want = reference_bigru_co(enc, xs);
        for (size_t k = 0; k < want.size(); ++k)
            EXPECT_NEAR(got[i][static_cast<int64_t>(k)].item<double>(), want[k], 2e-5) << i << " " << k;
    }
    // Normalisation and the dropped contacts.
    const auto& m = e.mean();
    const auto& s = e.std();
    EXPECT_FLOAT_EQ(in.motions[1][3][2].item<float>(), (clips[1].row(3)[2] - m[2]) / s[2]);
    EXPECT_EQ(in.motions.size(2), 8);
    EXPECT_EQ(in.motions[0][16].abs().sum().item<float>(), 0.f);  // zero padding
}

TEST(GuoEvaluator, MotionEmbeddingIgnoresBatchOrderAndTrailingFrames) {
    auto e                                   = tiny_evaluator();
    std::vector<motion::FeatureFrames> clips = {random_clip(17, 12, 1), random_clip(30, 12, 2),
                                                random_clip(9, 12, 3), random_clip(44, 12, 4),
                                                random_clip(40, 12, 5)};
    auto all                                 = e.embed_motion(clips);  // [5, 4]
    ASSERT_EQ(all.sizes().vec(), (Shape{5, 4}));
    for (size_t i = 0; i < clips.size(); ++i) {
        auto one = e.embed_motion({clips[i]});
        EXPECT_TRUE(torch::allclose(one[0], all[static_cast<int64_t>(i)], 1e-5, 1e-6)) << i;
    }
    auto rev = e.embed_motion({clips[4], clips[3], clips[2], clips[1], clips[0]});
    for (int64_t i = 0; i < 5; ++i) EXPECT_TRUE(torch::allclose(rev[4 - i], all[i], 1e-5, 1e-6)) << i;
    // 17 frames read as 16, 44 as the first 40 (max_motion_length): extra frames change nothing.
    auto cut = [](const motion::FeatureFrames& f, int n) {
        motion::FeatureFrames g(n, f.dim);
        std::copy(f.values.begin(), f.values.begin() + static_cast<long>(n) * f.dim, g.values.begin());
        return g;
    };
    EXPECT_TRUE(torch::equal(e.embed_motion({cut(clips[0], 16)})[0], e.embed_motion({clips[0]})[0]));
    auto longer = clips[0];
    for (int t = 0; t < 3; ++t) longer.row(16)[t] += 100.f;  // frame 16 is beyond the multiple
    EXPECT_TRUE(torch::equal(e.embed_motion({longer})[0], e.embed_motion({cut(clips[0], 16)})[0]));
    EXPECT_TRUE(torch::equal(e.embed_motion({cut(clips[3], 40)})[0], e.embed_motion({clips[3]})[0]));
    // Too short, wrong dim: BadInput.
    EXPECT_THROW((void)e.embed_motion({random_clip(3, 12, 6)}), Error);
    EXPECT_THROW((void)e.embed_motion({random_clip(8, 13, 6)}), Error);
}

TEST(GuoEvaluator, TextEmbeddingIgnoresBatchOrder) {
    auto e                        = tiny_evaluator();
    std::vector<std::string> caps = {"walk/VERB", "a/DET person/NOUN walk/VERB forward/ADV slowly/ADV",
                                     "the/DET arm/NOUN"};
    auto all                      = e.embed_text(caps);
    for (size_t i = 0; i < caps.size(); ++i)
        EXPECT_TRUE(torch::allclose(e.embed_text({caps[i]})[0], all[static_cast<int64_t>(i)], 1e-5, 1e-6))
            << i;
}

TEST(GuoEvaluator, SaveLoadRoundTripIsBitIdentical) {
    test::TempDir dir;
    auto e = tiny_evaluator(11);
    e.set_source("unit test");
    e.save(dir / "eval.pfb");
    auto f = GuoEvaluator::load(dir / "eval.pfb");
    EXPECT_EQ(f.config().to_json(), e.config().to_json());
    EXPECT_EQ(f.vocabulary(), e.vocabulary());
    EXPECT_EQ(f.source(), "unit test");
    EXPECT_EQ(f.mean(), e.mean());
    std::vector<std::string> caps            = {"a/DET person/NOUN walk/VERB forward/ADV", "jump/VERB"};
    std::vector<motion::FeatureFrames> clips = {random_clip(23, 12, 7), random_clip(40, 12, 8)};
    EXPECT_TRUE(torch::equal(f.embed_text(caps), e.embed_text(caps)));
    EXPECT_TRUE(torch::equal(f.embed_motion(clips), e.embed_motion(clips)));
    // The document as the converter writes it.
    auto r = io::BundleReader::open(dir / "eval.pfb");
    auto j = nlohmann::json::parse(r.json());
    EXPECT_EQ(j["kind"], "guo_evaluator");
    EXPECT_EQ(j["format_version"], 1);
    EXPECT_EQ(j["vocabulary"][0], "unk");
    EXPECT_EQ(j["config"]["dim_pose"], 12);
    EXPECT_TRUE(r.has("text_encoder.gru.weight_ih_l0_reverse"));
    EXPECT_TRUE(r.has("movement_encoder.main.0.weight"));
    EXPECT_EQ(r.tensor("word_vectors").shape, (Shape{12, 6}));
}

TEST(GuoEvaluator, LoadNamesTheWrongEntry) {
    test::TempDir dir;
    auto e = tiny_evaluator();
    // A file whose movement_encoder.main.3.weight has the wrong shape.
    io::BundleWriter w;
    nlohmann::json j = {{"kind", "guo_evaluator"},
                        {"format_version", 1},
                        {"config", nlohmann::json::parse(e.config().to_json())},
                        {"vocabulary", e.vocabulary()},
                        {"source", "x"}};
    w.set_json(j.dump());
    for (const auto& [name, t] : e.named_tensors()) {
        auto c = t.contiguous();
        if (name == "movement_encoder.main.3.weight") c = torch::zeros({5, 6, 3});
        w.add_f32(name, c.sizes().vec(),
                  std::span<const float>(c.data_ptr<float>(), static_cast<size_t>(c.numel())));
    }
    w.write(dir / "bad.pfb");
    try {
        (void)GuoEvaluator::load(dir / "bad.pfb");
        FAIL();
    } catch (const Error& err) {
        EXPECT_EQ(err.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(err.what()).find("movement_encoder.main.3.weight"), std::string::npos)
            << err.what();
    }
    // A missing entry, and another kind.
    io::BundleWriter w2;
    w2.set_json(j.dump());
    for (const auto& [name, t] : e.named_tensors()) {
        if (name == "text_encoder.gru.bias_hh_l0_reverse") continue;
        auto c = t.contiguous();
        w2.add_f32(name, c.sizes().vec(),
                   std::span<const float>(c.data_ptr<float>(), static_cast<size_t>(c.numel())));
    }
    w2.write(dir / "missing.pfb");
    try {
        (void)GuoEvaluator::load(dir / "missing.pfb");
        FAIL();
    } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find("text_encoder.gru.bias_hh_l0_reverse"), std::string::npos)
            << err.what();
    }
    io::BundleWriter w3;
    w3.set_json("{\"kind\": \"pae\"}");
    w3.write(dir / "pae.pfb");
    EXPECT_THROW((void)GuoEvaluator::load(dir / "pae.pfb"), Error);
}

}  // namespace
}  // namespace phasefusion::eval
