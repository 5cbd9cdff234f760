#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace phasefusion::text {

// OpenAI CLIP's byte-level BPE tokenizer (simple_tokenizer.py and clip.tokenize @ d05afc43),
// reproduced id for id: CLIP's text cleaning (ftfy.fix_text, html.unescape, whitespace, lower;
// see clip_text_clean.h), its pre-tokenizer, bytes_to_unicode, BPE with the first 48,894 merges
// of bpe_simple_vocab_16e6.txt.gz, and the 49,408-entry vocabulary (256 bytes, 256 bytes + "</w>",
// the merges, <|startoftext|>, <|endoftext|>).
//
// Thread-safe: all methods are const; the per-word BPE cache (bounded, as CLIP's dict is not) is
// guarded by a mutex.
class ClipTokenizer {
  public:
    // The gzip'd merges file (bpe_simple_vocab_16e6.txt.gz); errors name the file and line.
    static ClipTokenizer from_file(const std::filesystem::path& vocab_gz);

    ClipTokenizer(ClipTokenizer&&) noexcept;
    ClipTokenizer& operator=(ClipTokenizer&&) noexcept;
    ~ClipTokenizer();

    // Longer captions are refused (BadInput, field "text"): CLIP reads 77 tokens, and cleaning
    // megabytes of text first would only cost time and memory.
    static constexpr std::size_t kMaxTextBytes = 1u << 20;

    std::vector<int> encode(std::string_view text) const;  // BPE ids, no start/end tokens
    // [start] ids [end], at most context_length ids (truncate=true behaviour), no padding.
    std::vector<int> tokenize(std::string_view text, int context_length = 77) const;
    int start_token() const;  // 49406
    int end_token() const;    // 49407
    int vocab_size() const;   // 49408

    // BPE ids of one pre-tokenized piece (UTF-8, no cache, no special tokens). Long pieces use a
    // heap; reference_algorithm forces simple_tokenizer's own quadratic loop (for tests).
    std::vector<int> encode_word(std::string_view piece_utf8, bool reference_algorithm = false) const;

    // The vocabulary entry of an id in CLIP's byte-to-unicode spelling ("walk</w>"), for tests
    // and debugging.
    const std::string& token_text(int id) const;

  private:
    struct Vocabulary;
    struct Cache;
    explicit ClipTokenizer(std::unique_ptr<const Vocabulary> vocab);

    std::vector<int> bpe(std::string_view piece_utf8) const;

    std::unique_ptr<const Vocabulary> vocab_;
    std::unique_ptr<Cache> cache_;
};

// CLIP's bytes_to_unicode(): byte -> the printable code point that stands for it in the vocabulary
// (printable Latin-1 bytes map to themselves, the rest to U+0100 and up), in vocabulary order.
struct ByteSymbol {
    unsigned char byte;
    char32_t symbol;
};
std::vector<ByteSymbol> clip_bytes_to_unicode();

}  // namespace phasefusion::text
