// Reading the wink-embeddings word-vector package: which words are taken (the most frequent ones the
// vocabulary can hold, plus `also`), which numbers are the vector, and errors naming the file.
// The fixture has the package's layout with 3-d vectors; each array ends with the norm and the
// word index, as in the package.
#include "text/word_vectors.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "support/temp_dir.h"

namespace phasefusion::text {
namespace {

const std::string kHeader =
    R"({"precision":8,"l2NormIndex":3,"wordIndex":4,"size":9,"dimensions":3,)"
    R"("words":["the","walk","Upper","n't","e.g.","strolls","\u00e9t\u00e9","jog","run"],)";
const std::string kVectors =
    R"("vectors":{"the":[0.1,0.2,0.3,0.37,0],"walk":[1,2,3,3.7,1],"Upper":[9,9,9,15.6,2],)"
    R"("n't":[-0.5,0.25,-1e-3,0.56,3],"e.g.":[7,7,7,12.1,4],"strolls":[4,5,6,8.77,5],)"
    R"("\u00e9t\u00e9":[8,8,8,13.9,6],"jog":[-1,-2,-3,3.7,7],"run":[0.5,0.5,0.5,0.87,8]},)";
const std::string kFile = kHeader + kVectors + R"("unkVector":[0,0,0]})";

class WordVectorsTest : public ::testing::Test {
  protected:
    std::filesystem::path write(const std::string& name, const std::string& text) {
        auto p = dir_ / name;
        write_file_atomic(p, text);
        return p;
    }
    test::TempDir dir_;
};

std::vector<float> row_of(const WordVectors& v, const std::string& word) {
    for (size_t i = 0; i < v.words.size(); ++i)
        if (v.words[i] == word) return {v.row(i), v.row(i) + v.dim};
    ADD_FAILURE() << "no word " << word;
    return {};
}

TEST_F(WordVectorsTest, TopNTakesTheMostFrequentUsableWordsInFileOrder) {
    auto file       = write("wv.json", kFile);
    WordVectors two = read_wink_word_vectors(file, 2, {});
    EXPECT_EQ(two.dim, 3);
    EXPECT_EQ(two.words, (std::vector<std::string>{"the", "walk"}));
    ASSERT_EQ(two.values.size(), 2u * 3);
    // "Upper" (a capital) and "e.g." (a full stop) are skipped and not counted; "n't" is a word.
    WordVectors four = read_wink_word_vectors(file, 4, {});
    EXPECT_EQ(four.words, (std::vector<std::string>{"the", "walk", "n't", "strolls"}));
    // An escaped non-ASCII word is never usable either.
    WordVectors all = read_wink_word_vectors(file, 100, {});
    EXPECT_EQ(all.words, (std::vector<std::string>{"the", "walk", "n't", "strolls", "jog", "run"}));
    EXPECT_EQ(all.values.size(), all.words.size() * 3);
}

TEST_F(WordVectorsTest, ValuesAreTheFirstDimensionsNumbers) {
    WordVectors v = read_wink_word_vectors(write("wv.json", kFile), 100, {});
    // The 4th and 5th numbers (norm, index) are not part of the vector.
    EXPECT_EQ(row_of(v, "the"), (std::vector<float>{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(row_of(v, "walk"), (std::vector<float>{1.f, 2.f, 3.f}));
    EXPECT_EQ(row_of(v, "n't"), (std::vector<float>{-0.5f, 0.25f, -1e-3f}));
    EXPECT_EQ(row_of(v, "jog"), (std::vector<float>{-1.f, -2.f, -3.f}));
    EXPECT_EQ(v.values[3 * 5 + 2], 0.5f);  // run, last column: rows are [V, dim] row-major
}

TEST_F(WordVectorsTest, AlsoWordsAreTakenBeyondTopNOnce) {
    auto file     = write("wv.json", kFile);
    WordVectors v = read_wink_word_vectors(file, 2, {"strolls", "run", "the", "absent", "Upper"});
    // strolls and run lie beyond the top 2 but were asked for; "the" is not taken twice; a word
    // missing from the file and one the vocabulary cannot hold are not taken.
    EXPECT_EQ(v.words, (std::vector<std::string>{"the", "walk", "strolls", "run"}));
    EXPECT_EQ(row_of(v, "strolls"), (std::vector<float>{4.f, 5.f, 6.f}));
    EXPECT_EQ(row_of(v, "run"), (std::vector<float>{0.5f, 0.5f, 0.5f}));
    WordVectors none_frequent = read_wink_word_vectors(file, 0, {"jog"});
    EXPECT_EQ(none_frequent.words, (std::vector<std::string>{"jog"}));
}

TEST_F(WordVectorsTest, MalformedFilesThrowBadInputNamingTheFile) {
    struct Case {
        std::string name, text;
    };
    const std::vector<Case> cases = {
        {"truncated.json", kFile.substr(0, kHeader.size() + 60)},
        {"truncated_in_word.json", kFile.substr(0, kHeader.size() + 13)},
        {"short_vector.json",
         kHeader + R"("vectors":{"the":[0.1,0.2,0.3,0.37,0],"walk":[1,2]},"unkVector":[0,0,0]})"},
        {"no_vectors.json", kHeader + R"("unkVector":[0,0,0]})"},
        {"empty_vectors.json", kHeader + R"("vectors":{}})"},
        {"vectors_before_dimensions.json", R"({"vectors":{"the":[1,2,3]},"dimensions":3})"},
        {"bad_number.json", kHeader + R"("vectors":{"the":[0.1,x,0.3]}})"},
        {"not_json.json", "the 0.1 0.2 0.3\nwalk 1 2 3\n"},
        {"empty.json", ""},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.name);
        auto file = write(c.name, c.text);
        try {
            read_wink_word_vectors(file, 100, {});
            ADD_FAILURE() << "accepted " << c.name;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
            EXPECT_EQ(e.where().file, file.string()) << e.what();
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
    }
}

TEST_F(WordVectorsTest, MissingFileIsAnIoError) {
    try {
        read_wink_word_vectors(dir_ / "missing.json", 10, {});
        FAIL() << "read a missing file";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
        EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace phasefusion::text
