#pragma once

#include <string_view>

namespace phasefusion {

// Calls fn(line_number, line) for each line of `text` (1-based numbers; '\n' or "\r\n" ends a
// line, neither is passed on; a last line without a newline counts). The one line splitter of the
// text parsers, so every one of them numbers lines the same way in its error messages.
template <typename Fn>
void for_each_line(std::string_view text, Fn&& fn) {
    long line_no = 0;
    size_t pos   = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        pos                   = end + 1;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        fn(++line_no, line);
    }
}

}  // namespace phasefusion
