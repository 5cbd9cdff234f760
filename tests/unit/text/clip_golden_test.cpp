// Every case of ../shared/golden/clip_tokens.jsonl: clip.tokenize(text, truncate=True) from
// openai/CLIP @ d05afc43 with ftfy 6.3.1, zero padding removed.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/shared_data.h"
#include "text/clip_tokenizer.h"

namespace phasefusion::text {
namespace {

std::string join(const std::vector<int>& ids) {
    std::string out;
    for (int id : ids) out += (out.empty() ? "" : " ") + std::to_string(id);
    return out;
}

TEST(ClipGolden, EveryCaseMatchesOpenAIClip) {
    const auto golden = test::shared_path("golden/clip_tokens.jsonl");
    const auto vocab  = test::shared_path("data/clip/bpe_simple_vocab_16e6.txt.gz");
    ASSERT_TRUE(test::has_shared("golden/clip_tokens.jsonl"));
    ASSERT_TRUE(test::has_shared("data/clip/bpe_simple_vocab_16e6.txt.gz"));
    const ClipTokenizer tokenizer = ClipTokenizer::from_file(vocab);

    std::ifstream in(golden);
    std::string line;
    int n_cases = 0, n_passed = 0;
    for (int line_number = 1; std::getline(in, line); ++line_number) {
        if (line.empty()) continue;
        const auto j                = nlohmann::json::parse(line);
        const std::string text      = j.at("text").get<std::string>();
        const std::vector<int> want = j.at("ids").get<std::vector<int>>();
        const std::vector<int> got  = tokenizer.tokenize(text);
        ++n_cases;
        if (got == want) {
            ++n_passed;
            continue;
        }
        ADD_FAILURE() << "clip_tokens.jsonl:" << line_number << ": text " << j.at("text").dump()
                      << "\n  expected " << join(want) << "\n  got      " << join(got);
    }
    std::printf("CLIP golden: %d/%d cases match\n", n_passed, n_cases);
    EXPECT_EQ(n_cases, 123);
    EXPECT_EQ(n_passed, n_cases);
}

}  // namespace
}  // namespace phasefusion::text
