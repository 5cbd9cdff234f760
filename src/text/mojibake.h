#pragma once

#include <string>
#include <string_view>

// ftfy 6.3's mojibake detection and repair (ftfy.badness, ftfy.chardata and the encoding steps of
// ftfy/__init__.py), reimplemented on code-point strings from reading ftfy's source: text that was
// UTF-8, decoded as a single-byte encoding (Latin-1, Windows-125x, MacRoman, cp437) and perhaps
// re-encoded, is detected by ftfy's badness rules and decoded back.
namespace phasefusion::text {

// badness.is_bad(): true when the text holds one of ftfy's unlikely character sequences.
bool is_mojibake(std::u32string_view text);

// ftfy.fix_encoding() with the default configuration (restore_byte_a0, replace_lossy_sequences,
// decode_inconsistent_utf8 and fix_c1_controls on), repeated until nothing changes.
std::u32string fix_encoding(std::u32string_view text);

// fixes.fix_c1_controls(): U+0080..U+009F as the Windows-1252 characters of those bytes.
std::u32string fix_c1_controls(std::u32string_view text);

}  // namespace phasefusion::text
