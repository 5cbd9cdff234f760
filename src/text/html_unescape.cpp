#include "text/html_unescape.h"

#include <algorithm>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace phasefusion::text {
namespace {

struct EntityEntry {
    const char* name;
    const char32_t* value;
};
struct NumericReplacement {
    char32_t number;
    const char32_t* value;
};

#include "text/html_entity_table.inc"

struct EntityTables {
    std::unordered_map<std::string, std::u32string> html5;  // "amp;" -> "&", "amp" -> "&"
    std::unordered_map<std::string, std::u32string> upper;  // "EACUTE;" -> "\u00C9"
    std::unordered_map<char32_t, std::u32string> invalid_charrefs;
    std::unordered_set<char32_t> invalid_codepoints;
};

const EntityTables& tables() {
    static const EntityTables t = [] {
        EntityTables out;
        for (const auto& e : kHtml5Entities) out.html5.emplace(e.name, e.value);
        for (const auto& e : kUpperCaseEntities) out.upper.emplace(e.name, e.value);
        for (const auto& r : kInvalidCharrefs) out.invalid_charrefs.emplace(r.number, r.value);
        out.invalid_codepoints.insert(std::begin(kInvalidCodepoints), std::end(kInvalidCodepoints));
        return out;
    }();
    return t;
}

bool is_ascii_digit(char32_t c) {
    return c >= '0' && c <= '9';
}
bool is_ascii_hex(char32_t c) {
    return is_ascii_digit(c) || ((c | 0x20) >= 'a' && (c | 0x20) <= 'f');
}
bool is_ascii_alnum(char32_t c) {
    return is_ascii_digit(c) || ((c | 0x20) >= 'a' && (c | 0x20) <= 'z');
}

// A name made of code points below 0x80 as a std::string key; nullopt-like empty for others.
bool ascii_key(std::u32string_view s, std::string& key) {
    key.clear();
    for (char32_t c : s) {
        if (c >= 0x80) return false;
        key.push_back(static_cast<char>(c));
    }
    return true;
}

int hex_value(char32_t c) {
    return is_ascii_digit(c) ? int(c - '0') : int((c | 0x20) - 'a' + 10);
}

// html._replace_charref for "#digits", "#xhex" (an optional ';' included in `ref`).
std::u32string numeric_reference(std::u32string_view digits, int base) {
    // Python's int() has no limit; anything past U+10FFFF answers U+FFFD, so saturate there.
    std::uint32_t num = 0;
    for (char32_t c : digits) {
        num = num * static_cast<std::uint32_t>(base) + static_cast<std::uint32_t>(hex_value(c));
        if (num > 0x110000) num = 0x110000;
    }
    const auto& t = tables();
    if (auto it = t.invalid_charrefs.find(num); it != t.invalid_charrefs.end()) return it->second;
    if ((num >= 0xD800 && num <= 0xDFFF) || num > 0x10FFFF) return U"\uFFFD";
    if (t.invalid_codepoints.count(num)) return U"";
    return std::u32string(1, static_cast<char32_t>(num));
}

bool excluded_from_name(char32_t c) {
    return c == '\t' || c == '\n' || c == '\f' || c == ' ' || c == '<' || c == '&' || c == '#' || c == ';';
}

}  // namespace

std::u32string python_html_unescape(std::u32string_view text) {
    if (text.find(U'&') == std::u32string_view::npos) return std::u32string(text);
    const auto& t = tables();
    std::u32string out;
    out.reserve(text.size());
    std::string key;
    std::size_t i = 0;
    while (i < text.size()) {
        if (text[i] != U'&') {
            out.push_back(text[i++]);
            continue;
        }
        // &(#[0-9]+;?|#[xX][0-9a-fA-F]+;?|[^\t\n\f <&#;]{1,32};?)
        const std::size_t start = i + 1;
        std::size_t j           = start;
        if (j < text.size() && text[j] == U'#') {
            std::size_t k = j + 1;
            int base      = 10;
            if (k < text.size() && is_ascii_digit(text[k])) {
                while (k < text.size() && is_ascii_digit(text[k])) ++k;
            } else if (k + 1 < text.size() && (text[k] == U'x' || text[k] == U'X') &&
                       is_ascii_hex(text[k + 1])) {
                base = 16;
                ++k;
                while (k < text.size() && is_ascii_hex(text[k])) ++k;
            } else {
                out.push_back(text[i++]);  // "&#" with nothing numeric: not a reference
                continue;
            }
            const std::size_t digits_begin = base == 16 ? j + 2 : j + 1;
            out += numeric_reference(text.substr(digits_begin, k - digits_begin), base);
            if (k < text.size() && text[k] == U';') ++k;
            i = k;
            continue;
        }
        while (j < text.size() && j - start < 32 && !excluded_from_name(text[j])) ++j;
        if (j == start) {
            out.push_back(text[i++]);
            continue;
        }
        if (j < text.size() && text[j] == U';') ++j;
        const std::u32string_view name = text.substr(start, j - start);
        i                              = j;
        if (ascii_key(name, key)) {
            if (auto it = t.html5.find(key); it != t.html5.end()) {
                out += it->second;
                continue;
            }
        }
        // The longest prefix (at least two characters) that is a known name.
        bool found = false;
        for (std::size_t x = name.size() - 1; x > 1 && !found; --x) {
            if (!ascii_key(name.substr(0, x), key)) continue;
            if (auto it = t.html5.find(key); it != t.html5.end()) {
                out += it->second;
                out += name.substr(x);
                found = true;
            }
        }
        if (!found) {
            out.push_back(U'&');
            out += name;
        }
    }
    return out;
}

std::u32string ftfy_unescape_html(std::u32string_view text) {
    const auto& t = tables();
    std::u32string out;
    out.reserve(text.size());
    std::string key;
    std::size_t i = 0;
    while (i < text.size()) {
        if (text[i] != U'&') {
            out.push_back(text[i++]);
            continue;
        }
        // &#?[0-9A-Za-z]{1,24};  (the run of letters and digits must end right at the ';')
        std::size_t j = i + 1;
        if (j < text.size() && text[j] == U'#') ++j;
        std::size_t k = j;
        while (k < text.size() && is_ascii_alnum(text[k])) ++k;
        const std::size_t run = k - j;
        if (run < 1 || run > 24 || k >= text.size() || text[k] != U';') {
            out.push_back(text[i++]);
            continue;
        }
        const std::u32string_view ref = text.substr(i, k + 1 - i);  // "&...;"
        i                             = k + 1;
        ascii_key(ref.substr(1), key);
        if (ref[1] != U'#') {
            if (auto it = t.html5.find(key); it != t.html5.end()) {
                out += it->second;
            } else if (auto up = t.upper.find(key); up != t.upper.end()) {
                out += up->second;
            } else {
                out += ref;
            }
            continue;
        }
        // Numeric: decoded only when html.unescape consumed the whole reference.
        std::u32string decoded = python_html_unescape(ref);
        if (decoded.find(U';') != std::u32string::npos)
            out += ref;
        else
            out += decoded;
    }
    return out;
}

}  // namespace phasefusion::text
