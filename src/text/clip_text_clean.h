#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace phasefusion::text {

// CLIP's text preparation (openai/CLIP simple_tokenizer.py @ d05afc43), on code points:
//   basic_clean:      ftfy.fix_text, html.unescape twice, strip
//   whitespace_clean: every run of whitespace (the `regex` module's \s) -> one space, strip
//   then str.lower().
// Invalid UTF-8 bytes in `utf8` each read as U+FFFD.
std::u32string clip_clean_text(std::string_view utf8);

// simple_tokenizer's `pat`, applied with regex.findall on cleaned text (IGNORECASE):
//   <|startoftext|>|<|endoftext|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+
// Whitespace between pieces is dropped (and U+0345, which under IGNORECASE matches nothing).
std::vector<std::u32string> clip_pretokenize(std::u32string_view cleaned);

}  // namespace phasefusion::text
