// ClipTextEncoder: captions through the real CLIP tokenizer into the fixture's text tower, the
// cache in front of it, and that a changed archive never gets stale features.
#include "text/clip_text_encoder.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "clip_fixture.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::text {
namespace {

// Max abs difference allowed between two rows holding the same tokens (features are O(1)).
constexpr double kRowTol = 1e-5;

using FileState = TextFeatureCache::FileState;

const char* const kVocab = "data/clip/bpe_simple_vocab_16e6.txt.gz";

std::shared_ptr<const ClipTokenizer> tokenizer() {
    static const auto t =
        std::make_shared<const ClipTokenizer>(ClipTokenizer::from_file(test::shared_path(kVocab)));
    return t;
}

TEST(ClipTextEncoder, EncodeIsTheModelOnPaddedTokenizerIds) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_tiny.pt"));
    ASSERT_TRUE(test::has_shared(kVocab));
    ClipTextEncoder encoder(dir / "clip_tiny.pt", test::shared_path(kVocab));
    EXPECT_EQ(encoder->dim(), 96);
    EXPECT_FALSE(encoder->trainable());
    EXPECT_TRUE(encoder->parameters().empty()) << "frozen CLIP weights must not reach optimisers";

    const std::vector<std::string> captions = {"a person walks forward", "", "A person walks   forward"};
    const torch::Tensor ids                 = encoder->token_ids(captions);
    ASSERT_EQ(ids.sizes(), (std::vector<int64_t>{3, 77}));
    EXPECT_EQ(ids[1][0].item<int64_t>(), 49406);
    EXPECT_EQ(ids[1][1].item<int64_t>(), 49407);
    EXPECT_EQ(ids[1].slice(0, 2).abs().sum().item<int64_t>(), 0) << "zero padding after the end token";
    const std::vector<int> walk = tokenizer()->tokenize(captions[0]);
    for (size_t j = 0; j < walk.size(); ++j)
        EXPECT_EQ(ids[0][static_cast<int64_t>(j)].item<int64_t>(), walk[j]);

    const torch::Tensor got  = encoder->encode(captions);
    const torch::Tensor want = ClipTextModel(encoder->model())->forward(ids);
    ASSERT_EQ(got.sizes(), (std::vector<int64_t>{3, 96}));
    // Not bitwise: BLAS kernels may round a row differently by where it falls in the matrix (seen:
    // 8.5e-7 with OPENBLAS_CORETYPE=Haswell). kRowTol is 10x that; different captions differ by ~1.
    EXPECT_LE((got - want).abs().max().item<double>(), kRowTol);
    // CLIP lower-cases and collapses whitespace, so rows 0 and 2 are the same caption to it.
    EXPECT_LE((got[0] - got[2]).abs().max().item<double>(), kRowTol);
    EXPECT_GT((got[0] - got[1]).abs().max().item<double>(), 0.1);
}

TEST(ClipTextEncoder, RepeatedCaptionsAreServedFromTheCache) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_tiny.pt"));
    ClipTextEncoder encoder(load_clip_text_model(dir / "clip_tiny.pt"), tokenizer());
    const torch::Tensor first = encoder->encode({"jump", "walk", "jump"});
    EXPECT_EQ(encoder->cache().size(), 2u);
    EXPECT_EQ(encoder->cache().hits(), 0u);
    EXPECT_EQ(encoder->cache().misses(), 3u);
    // Rows 0 and 2 were computed at different batch positions: equal to BLAS rounding only.
    EXPECT_LE((first[0] - first[2]).abs().max().item<double>(), kRowTol);
    const torch::Tensor second = encoder->encode({"walk", "jump"});
    EXPECT_EQ(encoder->cache().hits(), 2u);
    EXPECT_EQ(encoder->cache().misses(), 3u);
    // Served from the cache: the stored row itself, bit for bit (that is the cache's contract).
    EXPECT_TRUE(torch::equal(second[0], first[1]));
    EXPECT_TRUE(torch::equal(second[1], first[0]) || torch::equal(second[1], first[2]));
    EXPECT_EQ(encoder->encode({}).sizes(), (std::vector<int64_t>{0, 96}));
}

TEST(ClipTextEncoder, PersistedCacheIsReusedAndChangedWeightsInvalidateIt) {
    const auto dir = test::clip_fixture_dir();
    ASSERT_TRUE(std::filesystem::exists(dir / "clip_tiny.pt"));
    test::TempDir tmp;
    const auto cache_file                   = tmp / "clip_tiny.pt.features.pfb";
    const std::vector<std::string> captions = {"a man kicks", "a woman dances slowly"};

    torch::Tensor original;
    {
        ClipTextEncoder encoder(load_clip_text_model(dir / "clip_tiny.pt"), tokenizer(), cache_file);
        EXPECT_EQ(encoder->cache().file_state(), FileState::Absent);
        original = encoder->encode(captions);
        encoder->save_cache();
        ASSERT_TRUE(std::filesystem::exists(cache_file));
    }
    {
        ClipTextEncoder same(load_clip_text_model(dir / "clip_tiny.pt"), tokenizer(), cache_file);
        EXPECT_EQ(same->cache().file_state(), FileState::Loaded);
        EXPECT_TRUE(torch::equal(same->encode(captions), original));
        EXPECT_EQ(same->cache().hits(), 2u);
        EXPECT_EQ(same->cache().misses(), 0u);
    }
    // The same file name with other weights (a user replacing the archive): the cached features
    // must not be served, and the new ones are what the changed model computes.
    ClipTextModel changed = load_clip_text_model(dir / "clip_tiny.pt");
    {
        torch::NoGradGuard no_grad;
        changed->named_parameters()["ln_final.bias"].add_(0.25);
    }
    ClipTextEncoder encoder(changed, tokenizer(), cache_file);
    EXPECT_EQ(encoder->cache().file_state(), FileState::Stale);
    const torch::Tensor fresh = encoder->encode(captions);
    EXPECT_EQ(encoder->cache().misses(), 2u);
    EXPECT_GT((fresh - original).abs().max().item<double>(), 1e-3);
    EXPECT_TRUE(torch::equal(fresh, changed->forward(encoder->token_ids(captions))));
    encoder->save_cache();
    ClipTextEncoder reread(changed, tokenizer(), cache_file);
    EXPECT_EQ(reread->cache().file_state(), FileState::Loaded);
}

}  // namespace
}  // namespace phasefusion::text
