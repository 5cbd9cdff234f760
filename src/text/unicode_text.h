#pragma once

#include <optional>
#include <string>
#include <string_view>

// Code-point strings and the few Unicode facts the CLIP tokenizer needs, with the exact
// definitions of the Python functions it reproduces (CPython 3.11's str methods and re module,
// and the third-party `regex` module that CLIP's simple_tokenizer.py imports as `re`). Character
// data comes from ICU; nothing here keeps state, so everything is thread-safe.
namespace phasefusion::text {

// UTF-8 -> code points. Each byte of an invalid sequence becomes one U+FFFD: what Python gets from
// a command line (surrogateescape gives one lone surrogate a byte) after ftfy's fix_surrogates.
std::u32string decode_utf8_lossy(std::string_view bytes);
// Strict UTF-8 as Python's bytes.decode("utf-8") checks it (no overlongs, surrogates or values
// above U+10FFFF); nullopt where Python raises UnicodeDecodeError.
std::optional<std::u32string> decode_utf8_strict(std::string_view bytes);
std::string encode_utf8(std::u32string_view text);

// Python str.isspace() / re's \s on str: Zs, or bidi class WS, B or S (includes U+001C..U+001F).
bool is_python_space(char32_t c);
// The `regex` module's \s: the Unicode White_Space property (excludes U+001C..U+001F).
bool is_regex_space(char32_t c);
// Python re's \w on str: str.isalnum() or '_'.
bool is_python_word(char32_t c);
// Python re's \d on str: general category Nd.
bool is_python_digit(char32_t c);
// The `regex` module's [\p{L}] and [\p{N}]: general category L* and N*. (IGNORECASE, which CLIP's
// pattern uses, does not widen them: checked against regex on every code point.)
bool is_regex_letter(char32_t c);
bool is_regex_number(char32_t c);

// Python str.lower(): full lower-case mappings (U+0130 -> "i\u0307") and the final-sigma rule.
std::u32string python_lower(std::u32string_view text);
// unicodedata.normalize("NFC", text) and ("NFKC", text).
std::u32string nfc(std::u32string_view text);
std::u32string nfkc(std::u32string_view text);
// Python str.strip() with no argument.
std::u32string_view python_strip(std::u32string_view text);

}  // namespace phasefusion::text
