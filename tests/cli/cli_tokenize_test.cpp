// `phasefusion tokenize`: the contract other checks rely on (ids from <|startoftext|> to
// <|endoftext|>, space-separated, one line), and its errors.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

const std::string kVocab = "data/clip/bpe_simple_vocab_16e6.txt.gz";

TEST(CliTokenize, HelpShowsTheContractFlags) {
    const RunResult r = run({"tokenize", "--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_NE(r.out.find("--vocab"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--text"), std::string::npos) << r.out;
}

TEST(CliTokenize, PrintsGoldenIdsOnOneLine) {
    ASSERT_TRUE(has_shared(kVocab));
    const RunResult r = run({"tokenize", "--vocab", shared_path(kVocab).string(), "--text",
                             "a person walks forward and turns left"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.out, "49406 320 2533 8192 2342 537 3185 1823 49407\n");
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(CliTokenize, MatchesGoldenFileForEdgeCases) {
    // A few of the golden lines through the CLI: HTML entities, mojibake, truncation to 77.
    ASSERT_TRUE(has_shared("golden/clip_tokens.jsonl"));
    std::ifstream in(shared_path("golden/clip_tokens.jsonl"));
    std::string line;
    for (int line_number = 1; std::getline(in, line); ++line_number) {
        if (line_number != 93 && line_number != 113 && line_number != 122) continue;
        const auto j = nlohmann::json::parse(line);
        std::string want;
        for (int id : j.at("ids").get<std::vector<int>>())
            want += (want.empty() ? "" : " ") + std::to_string(id);
        const RunResult r = run(
            {"tokenize", "--vocab", shared_path(kVocab).string(), "--text", j.at("text").get<std::string>()});
        ASSERT_EQ(r.exit_code, 0) << r.describe();
        EXPECT_EQ(r.out, want + "\n") << "clip_tokens.jsonl:" << line_number;
    }
}

TEST(CliTokenize, EmptyTextIsStartAndEnd) {
    ASSERT_TRUE(has_shared(kVocab));
    const RunResult r = run({"tokenize", "--vocab", shared_path(kVocab).string(), "--text", ""});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.out, "49406 49407\n");
}

TEST(CliTokenize, MissingVocabIsOneErrorLineAndExit2) {
    TempDir dir;
    const std::string missing = (dir / "no_such_vocab.txt.gz").string();
    const RunResult r         = run({"tokenize", "--vocab", missing, "--text", "a person walks"});
    EXPECT_TRUE(is_input_error(r, {missing, "--vocab"}));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliTokenize, BrokenVocabIsOneErrorLineAndExit2) {
    TempDir dir;
    const auto broken = dir / "broken.txt.gz";
    write_bytes(broken, "this is not gzip\n");
    const RunResult r = run({"tokenize", "--vocab", broken.string(), "--text", "a person walks"});
    EXPECT_TRUE(is_input_error(r, {broken.string(), "not a gzip file"}));
    EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliTokenize, TextIsRequired) {
    const RunResult r = run({"tokenize", "--vocab", "x.gz"});
    EXPECT_EQ(r.exit_code, 2) << r.describe();
    EXPECT_NE(r.err.find("--text"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace phasefusion::test
