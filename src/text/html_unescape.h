#pragma once

#include <string>
#include <string_view>

namespace phasefusion::text {

// Python 3.11's html.unescape(): numeric references (with HTML5's replacements for invalid ones)
// and named references, including the legacy ones without a semicolon ("&amp" -> "&",
// "&notit;" -> "\u00ACit;") by longest known prefix.
std::u32string python_html_unescape(std::u32string_view text);

// ftfy 6's fixes.unescape_html(): only references that end in a semicolon, named ones from the
// HTML5 list plus all-caps spellings of lower-case names ("&EACUTE;"), and numeric ones that
// html.unescape decodes completely.
std::u32string ftfy_unescape_html(std::u32string_view text);

}  // namespace phasefusion::text
