#include "text/clip_tokenizer.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::text {
namespace {

std::filesystem::path vocab_path() {
    return test::shared_path("data/clip/bpe_simple_vocab_16e6.txt.gz");
}

const ClipTokenizer& tokenizer() {
    static const ClipTokenizer t = ClipTokenizer::from_file(vocab_path());
    return t;
}

std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_file(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

void write_gzip(const std::filesystem::path& p, const std::string& text) {
    gzFile f = gzopen(p.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(gzwrite(f, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
    gzclose(f);
}

std::string unpacked_vocab() {
    gzFile f = gzopen(vocab_path().c_str(), "rb");
    std::string out;
    char buf[1 << 15];
    int n = 0;
    while (f && (n = gzread(f, buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
    if (f) gzclose(f);
    return out;
}

// Runs `load` and returns the error it throws (fails the test if it throws none).
Error load_error(const std::filesystem::path& p) {
    try {
        ClipTokenizer::from_file(p);
    } catch (const Error& e) {
        return e;
    }
    ADD_FAILURE() << "loading " << p << " did not throw";
    return Error(ErrorKind::Internal, {}, "");
}

TEST(ClipTokenizer, SpecialTokensAndVocabularySize) {
    ASSERT_TRUE(test::has_shared("data/clip/bpe_simple_vocab_16e6.txt.gz"));
    EXPECT_EQ(tokenizer().start_token(), 49406);
    EXPECT_EQ(tokenizer().end_token(), 49407);
    EXPECT_EQ(tokenizer().vocab_size(), 49408);
    EXPECT_EQ(tokenizer().token_text(49406), "<|startoftext|>");
    EXPECT_EQ(tokenizer().token_text(320), "a</w>");  // bytes 0..255 then </w> forms then merges
    EXPECT_EQ(tokenizer().token_text(0), "!");
    EXPECT_EQ(tokenizer().token_text(256), "!</w>");
}

TEST(ClipTokenizer, EmptyTextIsStartThenEnd) {
    EXPECT_EQ(tokenizer().tokenize(""), (std::vector<int>{49406, 49407}));
    EXPECT_EQ(tokenizer().tokenize(" \t\r\n "), (std::vector<int>{49406, 49407}));
    EXPECT_TRUE(tokenizer().encode("").empty());
}

TEST(ClipTokenizer, TruncatesToContextLengthEndingWithEnd) {
    std::string text;
    for (int i = 0; i < 200; ++i) text += "walk ";
    const std::vector<int> ids = tokenizer().tokenize(text);
    ASSERT_EQ(ids.size(), 77u);
    EXPECT_EQ(ids.front(), 49406);
    EXPECT_EQ(ids.back(), 49407);
    EXPECT_EQ(ids[75], 2374);  // "walk</w>" right up to the forced end token
    const std::vector<int> short_ids = tokenizer().tokenize(text, 5);
    EXPECT_EQ(short_ids, (std::vector<int>{49406, 2374, 2374, 2374, 49407}));
    EXPECT_EQ(tokenizer().tokenize(text, 1), (std::vector<int>{49407}));
    EXPECT_THROW(tokenizer().tokenize(text, 0), Error);
}

TEST(ClipTokenizer, TokenizeWrapsEncode) {
    const std::vector<int> body = tokenizer().encode("a person walks forward");
    EXPECT_EQ(body, (std::vector<int>{320, 2533, 8192, 2342}));
    std::vector<int> wrapped{49406};
    wrapped.insert(wrapped.end(), body.begin(), body.end());
    wrapped.push_back(49407);
    EXPECT_EQ(tokenizer().tokenize("a person walks forward"), wrapped);
}

TEST(ClipTokenizer, HeapMergeEqualsSimpleTokenizersLoop) {
    // Long words take the O(n log n) merge; it must give the reference loop's ids exactly.
    std::mt19937 rng(7);
    const std::vector<std::string> alphabets = {"abcdefghijklmnopqrstuvwxyz", "aaaab", "ab",
                                                "\xe4\xb8\x80\xe4\xba\xba\xe8\xb5\xb0\xe5\x90\x91"};
    for (int round = 0; round < 200; ++round) {
        const std::string& alphabet = alphabets[static_cast<std::size_t>(round) % alphabets.size()];
        const bool cjk              = alphabet.size() == 12;
        std::string word;
        const int length = 32 + static_cast<int>(rng() % 400);
        for (int i = 0; i < length; ++i) {
            if (cjk) {
                word += alphabet.substr(3 * (rng() % 4), 3);
            } else {
                word += alphabet[rng() % alphabet.size()];
            }
        }
        ASSERT_EQ(tokenizer().encode_word(word), tokenizer().encode_word(word, true)) << word;
    }
    const std::string walks = "walkwalkwalkwalkwalkwalkwalkwalkwalkwalkwalkwalk";
    EXPECT_EQ(tokenizer().encode_word(walks), tokenizer().encode_word(walks, true));
}

TEST(ClipTokenizer, RefusesCaptionsOverTheLimit) {
    const std::string at_limit(ClipTokenizer::kMaxTextBytes, 'a');
    EXPECT_EQ(tokenizer().tokenize(at_limit).size(), 77u);
    try {
        tokenizer().tokenize(at_limit + "a");
        FAIL() << "no error for a caption over the limit";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(e.what()).find("text: the caption is 1048577 bytes"), std::string::npos)
            << e.what();
    }
}

TEST(ClipTokenizer, InvalidUtf8NeverThrows) {
    for (const std::string& text :
         {std::string("\xff\xfe walks"), std::string("\xc3"), std::string("a\0b", 3),
          std::string("\xed\xa0\x80\xed\xb0\x80"), std::string("\xf4\x90\x80\x80")}) {
        const std::vector<int> ids = tokenizer().tokenize(text);
        ASSERT_GE(ids.size(), 2u);
        EXPECT_EQ(ids.front(), 49406);
        EXPECT_EQ(ids.back(), 49407);
        for (int id : ids) EXPECT_TRUE(id >= 0 && id < 49408);
    }
}

TEST(ClipTokenizer, RepeatedAndConcurrentCallsAgree) {
    const std::vector<std::string> texts = {"a person jogs in a circle", "café naïve", "👍👍👍",
                                            "walk walk walk"};
    std::vector<std::vector<int>> first;
    for (const auto& t : texts) first.push_back(tokenizer().tokenize(t));
    std::vector<std::thread> threads;
    std::vector<int> mismatches(4, 0);
    for (int k = 0; k < 4; ++k)
        threads.emplace_back([&, k] {
            for (int rep = 0; rep < 50; ++rep)
                for (std::size_t i = 0; i < texts.size(); ++i)
                    if (tokenizer().tokenize(texts[i]) != first[i]) ++mismatches[static_cast<std::size_t>(k)];
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(mismatches, (std::vector<int>{0, 0, 0, 0}));
}

TEST(ClipTokenizerErrors, MissingFileNamesIt) {
    const Error e = load_error("/nonexistent/bpe_simple_vocab_16e6.txt.gz");
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/bpe_simple_vocab_16e6.txt.gz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--vocab"), std::string::npos);
}

TEST(ClipTokenizerErrors, NotGzip) {
    test::TempDir dir;
    write_file(dir / "vocab.txt.gz", "bpe_simple_vocab_16e6.txt#version: 0.2\ni n\n");
    const Error e = load_error(dir / "vocab.txt.gz");
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("vocab.txt.gz: not a gzip file"), std::string::npos) << e.what();
}

TEST(ClipTokenizerErrors, TruncatedGzip) {
    test::TempDir dir;
    const std::string packed = read_file(vocab_path());
    ASSERT_GT(packed.size(), 100000u);
    write_file(dir / "cut.gz", packed.substr(0, packed.size() / 2));
    const Error e = load_error(dir / "cut.gz");
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("cut.gz: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gzip"), std::string::npos) << e.what();
}

TEST(ClipTokenizerErrors, TooFewMergesNamesTheLastLine) {
    test::TempDir dir;
    write_gzip(dir / "short.gz", "\"bpe_simple_vocab_16e6.txt#version: 0.2\ni n\nt h\n");
    const Error e = load_error(dir / "short.gz");
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("short.gz:4: "), std::string::npos) << e.what();
}

TEST(ClipTokenizerErrors, MalformedMergeLineNamesItsLine) {
    test::TempDir dir;
    std::string text = unpacked_vocab();
    ASSERT_GT(text.size(), 100000u);
    // Replace line 100 (1-based) with a line of three fields.
    std::size_t pos = 0;
    for (int line = 1; line < 100; ++line) pos = text.find('\n', pos) + 1;
    const std::size_t end = text.find('\n', pos);
    text.replace(pos, end - pos, "a b c");
    write_gzip(dir / "bad.gz", text);
    const Error e = load_error(dir / "bad.gz");
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("bad.gz:100: "), std::string::npos) << e.what();
}

TEST(ClipBytesToUnicode, MatchesClipsTable) {
    const auto table = clip_bytes_to_unicode();
    ASSERT_EQ(table.size(), 256u);
    EXPECT_EQ(table[0].byte, '!');
    EXPECT_EQ(table[0].symbol, U'!');
    EXPECT_EQ(table[188].byte, 0);  // the first unprintable byte
    EXPECT_EQ(table[188].symbol, U'\u0100');
    bool space_found = false;
    for (const auto& s : table)
        if (s.byte == ' ') {
            space_found = true;
            EXPECT_EQ(s.symbol, U'\u0120');
        }
    EXPECT_TRUE(space_found);
}

}  // namespace
}  // namespace phasefusion::text
