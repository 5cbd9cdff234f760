#pragma once

#include <string>
#include <string_view>

namespace phasefusion::text {

// ftfy 6.3's fix_text() with its default TextFixerConfig, as CLIP's basic_clean calls it: the
// text is fixed one line at a time (a segment ends after each '\n', or after 1,000,000 code
// points), HTML entities are decoded unless a '<' has been seen in this or an earlier line, and
// each segment runs ftfy's fixers (unescape_html, fix_encoding, fix_c1_controls,
// fix_latin_ligatures, fix_character_width, uncurl_quotes, fix_line_breaks,
// remove_terminal_escapes, remove_control_chars, NFC) until it stops changing. Strings here
// never hold surrogates, so fix_surrogates has nothing to do.
std::u32string ftfy_fix_text(std::u32string_view text);

// The individual fixers (fixes.py), exposed for tests.
std::u32string fix_latin_ligatures(std::u32string_view text);
std::u32string fix_character_width(std::u32string_view text);
std::u32string uncurl_quotes(std::u32string_view text);
std::u32string fix_line_breaks(std::u32string_view text);
std::u32string remove_terminal_escapes(std::u32string_view text);
std::u32string remove_control_chars(std::u32string_view text);

}  // namespace phasefusion::text
