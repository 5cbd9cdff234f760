// The built-in text encoder: the vocabulary (lowercased words, <unk>, deterministic order, bundle
// round trip) and the model (shape, padding that does not leak into other rows).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/error.h"
#include "text/builtin_text_encoder.h"
#include "text/word_vocabulary.h"

namespace phasefusion::text {
namespace {

TEST(WordVocabulary, LowercasedWordsUnknownsAndRoundTrip) {
    EXPECT_EQ(WordVocabulary::split_words("A person WALKS, then   jumps!"),
              (std::vector<std::string>{"a", "person", "walks", "then", "jumps"}));
    EXPECT_EQ(WordVocabulary::split_words("don't stop"), (std::vector<std::string>{"don't", "stop"}));
    auto v = WordVocabulary::from_captions({"a person walks", "a person runs", "A dog"});
    EXPECT_EQ(v.word(0), "<pad>");
    EXPECT_EQ(v.word(1), "<unk>");
    EXPECT_EQ(v.word(2), "a");       // most frequent first
    EXPECT_EQ(v.word(3), "person");  // then by count, ties alphabetical
    EXPECT_EQ(v.size(), 7);
    auto ids = v.encode("A person flies", 8);
    EXPECT_EQ(ids, (std::vector<int>{2, 3, WordVocabulary::kUnknown}));
    EXPECT_EQ(v.encode("", 8), std::vector<int>{WordVocabulary::kUnknown});
    EXPECT_EQ(v.encode("a a a a a", 2).size(), 2u);
    auto back = WordVocabulary::parse(v.serialize(), "vocab");
    EXPECT_EQ(back.serialize(), v.serialize());
    EXPECT_EQ(back.encode("person walks", 8), v.encode("person walks", 8));
    EXPECT_THROW(WordVocabulary::parse("hello\nworld", "vocab"), Error);
    auto rare = WordVocabulary::from_captions({"a b", "a c"}, 2);
    EXPECT_EQ(rare.size(), 3);
    EXPECT_EQ(rare.encode("b", 4), std::vector<int>{WordVocabulary::kUnknown});
}

TEST(BuiltinTextEncoder, RowsDoNotDependOnTheirBatch) {
    torch::manual_seed(1);
    auto v = WordVocabulary::from_captions({"a person walks forward slowly", "a person jumps"});
    BuiltinTextConfig c;
    c.dim    = 32;
    c.ff_dim = 64;
    BuiltinTextEncoder enc(v, c);
    enc->eval();
    torch::NoGradGuard ng;
    EXPECT_TRUE(enc->trainable());
    EXPECT_FALSE(enc->parameters().empty());
    auto both = enc->encode({"a person walks forward slowly", "jumps"});
    EXPECT_EQ(both.sizes(), (std::vector<int64_t>{2, 32}));
    auto one = enc->encode({"jumps"});
    EXPECT_TRUE(torch::allclose(both[1], one[0], 1e-5, 1e-5));
    EXPECT_FALSE(torch::allclose(both[0], both[1], 1e-3, 1e-3));
}

}  // namespace
}  // namespace phasefusion::text
