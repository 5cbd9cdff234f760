#include "data/label_captions.h"

#include <gtest/gtest.h>

namespace phasefusion::data {
namespace {

TEST(LabelCaptions, ContentAndStyleMakeNaturalSentences) {
    auto c = captions_for_labels({"", "walk-turn-left", "elderly"});
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[0].text, "an elderly person walks and turns left");
    EXPECT_EQ(c[1].text, "a person walks and turns left like an elderly person");
    auto n = captions_for_labels({"", "raise-up-right-hand", "normal"});
    EXPECT_EQ(n[0].text, "a person raises the right hand");
    auto u = captions_for_labels({"", "spin-jump", "sleepy"});  // a verb first: conjugated, rest kept
    EXPECT_EQ(u[0].text, "a sleepy person spins jump");
}

TEST(LabelCaptions, DescriptionsConjugateLeadingVerbs) {
    auto c = captions_for_labels({"run/jog", "", ""});
    EXPECT_EQ(c[0].text, "a person runs or jogs");
    auto p = captions_for_labels({"playground - climb, sit, dangle legs", "", ""});
    EXPECT_EQ(p[0].text, "a person climbs, sits, dangles legs (playground)");
    for (const auto& cap : p) EXPECT_EQ(cap.text.find('#'), std::string::npos);
}

TEST(LabelCaptions, TokensAreLemmatisedWithCoarsePos) {
    auto t                        = tag_tokens("a person walks and turns left happily");
    std::vector<std::string> want = {"a/DET",     "person/NOUN", "walk/VERB",  "and/CCONJ",
                                     "turn/VERB", "left/ADJ",    "happily/ADV"};
    EXPECT_EQ(t, want);
}

}  // namespace
}  // namespace phasefusion::data
