#include "text/clip_text_clean.h"

#include "text/ftfy_fix.h"
#include "text/html_unescape.h"
#include "text/unicode_text.h"

namespace phasefusion::text {
namespace {

// One character of the pattern against one of the text under IGNORECASE. The pattern's letters
// are ASCII and the text is lower-cased already; the only non-ASCII case variant of them is
// U+017F LATIN SMALL LETTER LONG S, which simple case folding equates with 's'.
bool matches_ignore_case(char32_t text_char, char32_t pattern_char) {
    if (text_char == pattern_char) return true;
    if (pattern_char >= U'a' && pattern_char <= U'z' && text_char == pattern_char - 0x20) return true;
    return pattern_char == U's' && text_char == 0x017F;
}

// Length of `literal` matched at text[i], 0 if it does not match.
std::size_t match_literal(std::u32string_view text, std::size_t i, std::u32string_view literal) {
    if (text.size() - i < literal.size()) return 0;
    for (std::size_t k = 0; k < literal.size(); ++k)
        if (!matches_ignore_case(text[i + k], literal[k])) return 0;
    return literal.size();
}

constexpr std::u32string_view kFixedPieces[] = {
    U"<|startoftext|>", U"<|endoftext|>", U"'s", U"'t", U"'re", U"'ve", U"'m", U"'ll", U"'d"};

// [^\s\p{L}\p{N}] under IGNORECASE. The one code point that IGNORECASE changes: U+0345 COMBINING
// GREEK YPOGEGRAMMENI (Mn) matches no alternative of the pattern, because its case variant U+03B9
// is a letter, so findall skips it like a space (measured with the regex module on all code
// points).
bool is_other(char32_t c) {
    return c != 0x0345 && !is_regex_space(c) && !is_regex_letter(c) && !is_regex_number(c);
}

}  // namespace

std::u32string clip_clean_text(std::string_view utf8) {
    std::u32string text                = ftfy_fix_text(decode_utf8_lossy(utf8));
    text                               = python_html_unescape(python_html_unescape(text));
    const std::u32string_view stripped = python_strip(text);

    std::u32string collapsed;
    collapsed.reserve(stripped.size());
    for (std::size_t i = 0; i < stripped.size();) {
        if (is_regex_space(stripped[i])) {
            collapsed.push_back(U' ');
            while (i < stripped.size() && is_regex_space(stripped[i])) ++i;
        } else {
            collapsed.push_back(stripped[i++]);
        }
    }
    return python_lower(python_strip(collapsed));
}

std::vector<std::u32string> clip_pretokenize(std::u32string_view text) {
    std::vector<std::u32string> pieces;
    std::size_t i = 0;
    while (i < text.size()) {
        std::size_t len = 0;
        for (std::u32string_view literal : kFixedPieces)
            if ((len = match_literal(text, i, literal)) != 0) break;
        if (len == 0 && is_regex_letter(text[i])) {
            while (i + len < text.size() && is_regex_letter(text[i + len])) ++len;
        } else if (len == 0 && is_regex_number(text[i])) {
            len = 1;
        } else if (len == 0 && is_other(text[i])) {
            while (i + len < text.size() && is_other(text[i + len])) ++len;
        }
        if (len == 0) {
            ++i;  // whitespace (or U+0345): findall moves on
            continue;
        }
        pieces.emplace_back(text.substr(i, len));
        i += len;
    }
    return pieces;
}

}  // namespace phasefusion::text
