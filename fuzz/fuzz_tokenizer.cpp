// text::ClipTokenizer on arbitrary bytes (invalid UTF-8 included): tokenize, encode and the clean-up
// stages below them must not crash, hang or throw, and must keep their output invariants.
// The vocabulary is ../shared's bpe_simple_vocab_16e6.txt.gz (PHASEFUSION_CLIP_VOCAB overrides).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "fuzz_common.h"
#include "text/clip_text_clean.h"
#include "text/clip_tokenizer.h"
#include "text/unicode_text.h"

namespace {

std::unique_ptr<phasefusion::text::ClipTokenizer> g_tokenizer;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    const char* env  = std::getenv("PHASEFUSION_CLIP_VOCAB");
    const char* path = env && *env ? env : PF_CLIP_VOCAB;
    try {
        g_tokenizer = std::make_unique<phasefusion::text::ClipTokenizer>(
            phasefusion::text::ClipTokenizer::from_file(path));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz_tokenizer: cannot load the CLIP vocabulary: %s\n", e.what());
        std::abort();
    }
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    const std::string_view text    = fuzz::as_text(data, size);
    const text::ClipTokenizer& tok = *g_tokenizer;

    // Any exception here is a bug: the tokenizer has no bad input, only text.
    const std::vector<int> ids = tok.tokenize(text);
    if (ids.size() < 2 || ids.size() > 77) fuzz::fail("tokenize: length outside [2, 77]");
    if (ids.front() != tok.start_token() || ids.back() != tok.end_token())
        fuzz::fail("tokenize: start/end tokens");
    for (int id : ids)
        if (id < 0 || id >= tok.vocab_size()) fuzz::fail("tokenize: id outside the vocabulary");
    // The cleaned text is stripped with single spaces, and the pre-tokenizer covers all of it
    // but its spaces and U+0345.
    const std::u32string clean = text::clip_clean_text(text);
    if (!clean.empty() && (clean.front() == U' ' || clean.back() == U' ')) fuzz::fail("clean: not stripped");
    if (clean.find(U"  ") != std::u32string::npos) fuzz::fail("clean: double space");
    std::u32string joined, unspaced;
    for (const std::u32string& piece : text::clip_pretokenize(clean)) {
        if (piece.empty()) fuzz::fail("pretokenize: empty piece");
        joined += piece;
        // Long words take the heap merge: it must agree with simple_tokenizer's loop.
        const std::string utf8 = text::encode_utf8(piece);
        if (utf8.size() >= 32 && utf8.size() <= 1024 && tok.encode_word(utf8) != tok.encode_word(utf8, true))
            fuzz::fail("encode_word: heap merge differs from the reference loop");
    }
    // U+0345 is the one code point CLIP's IGNORECASE pattern matches with no alternative, so
    // findall skips it like whitespace (measured against Python's regex module).
    for (char32_t c : clean)
        if (!text::is_regex_space(c) && c != 0x0345) unspaced.push_back(c);
    if (joined != unspaced) fuzz::fail("pretokenize: pieces do not cover the text");

    // Special ids inside the sequence only where the cleaned text spells the special tokens.
    if (clean.find(U"<|") == std::u32string::npos)
        for (std::size_t i = 1; i + 1 < ids.size(); ++i)
            if (ids[i] == tok.start_token() || ids[i] == tok.end_token())
                fuzz::fail("tokenize: special token in the middle");
    return 0;
}
