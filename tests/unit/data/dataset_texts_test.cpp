#include "data/dataset_texts.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace phasefusion::data {
namespace {

TEST(DatasetTexts, ParsesHumanML3DLinesIncludingNanTimes) {
    std::string text =
        "a man kicks with his left leg.#a/DET man/NOUN kick/VERB with/ADP his/DET left/ADJ "
        "leg/NOUN#0.0#0.0\r\n"
        "\n"
        "a person walks then turns.#a/DET person/NOUN walk/VERB#1.5#4.25\n"
        "someone jumps#someone/PRON jump/VERB#nan#nan\n";
    auto c = parse_texts(text, "texts/000001.txt");
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c[0].text, "a man kicks with his left leg.");
    EXPECT_EQ(c[0].tokens.size(), 7u);
    EXPECT_EQ(c[0].tokens[2], "kick/VERB");
    EXPECT_TRUE(c[0].whole_clip());
    EXPECT_DOUBLE_EQ(c[1].start_seconds, 1.5);
    EXPECT_DOUBLE_EQ(c[1].end_seconds, 4.25);
    EXPECT_TRUE(c[2].whole_clip());
    auto again = parse_texts(format_texts(c), "x");
    ASSERT_EQ(again.size(), 3u);
    EXPECT_EQ(again[1].tokens, c[1].tokens);
    EXPECT_DOUBLE_EQ(again[1].end_seconds, 4.2);  // one decimal, as HumanML3D writes them... rounded
}

TEST(DatasetTexts, ErrorsNameFileAndLine) {
    try {
        parse_texts("ok#a/DET#0#0\nbroken line without fields\n", "texts/7.txt");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.where().file, "texts/7.txt");
        EXPECT_EQ(e.where().line, 2);
    }
    EXPECT_THROW(parse_texts("a#b#x#0\n", "t"), Error);
    EXPECT_THROW(parse_texts("a#b#3#1\n", "t"), Error);
    EXPECT_THROW(parse_texts("#b#0#0\n", "t"), Error);
}

}  // namespace
}  // namespace phasefusion::data
