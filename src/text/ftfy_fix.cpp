#include "text/ftfy_fix.h"

#include <unordered_map>

#include "text/html_unescape.h"
#include "text/mojibake.h"
#include "text/unicode_text.h"

namespace phasefusion::text {
namespace {

constexpr std::size_t kMaxDecodeLength = 1000000;  // TextFixerConfig.max_decode_length
constexpr int kMaxFixIterations        = 64;       // ftfy repeats until stable; bound it anyway

const std::unordered_map<char32_t, std::u32string_view>& ligatures() {
    // Latin ligatures and legacy digraphs; ligatures such as U+00E6 that are used on purpose stay.
    static const std::unordered_map<char32_t, std::u32string_view> map = {
        {U'\u0132', U"IJ"},      {U'\u0133', U"ij"}, {U'\u0149', U"\u02BCn"}, {U'\u01F1', U"DZ"},
        {U'\u01F2', U"Dz"},      {U'\u01F3', U"dz"}, {U'\u01C4', U"D\u017D"}, {U'\u01C5', U"D\u017E"},
        {U'\u01C6', U"d\u017E"}, {U'\u01C7', U"LJ"}, {U'\u01C8', U"Lj"},      {U'\u01C9', U"lj"},
        {U'\u01CA', U"NJ"},      {U'\u01CB', U"Nj"}, {U'\u01CC', U"nj"},      {U'\uFB00', U"ff"},
        {U'\uFB01', U"fi"},      {U'\uFB02', U"fl"}, {U'\uFB03', U"ffi"},     {U'\uFB04', U"ffl"},
        {U'\uFB05', U"\u017Ft"}, {U'\uFB06', U"st"},
    };
    return map;
}

const std::unordered_map<char32_t, std::u32string>& width_map() {
    // U+3000 IDEOGRAPHIC SPACE -> ' ', and every halfwidth/fullwidth form U+FF01..U+FFEF that
    // NFKC changes -> its NFKC form (chardata._build_width_map).
    static const auto map = [] {
        std::unordered_map<char32_t, std::u32string> m;
        m.emplace(U'\u3000', U" ");
        for (char32_t c = 0xFF01; c < 0xFFF0; ++c) {
            const std::u32string one(1, c);
            std::u32string alt = nfkc(one);
            if (alt != one) m.emplace(c, std::move(alt));
        }
        return m;
    }();
    return map;
}

bool is_removed_control(char32_t c) {
    return c <= 0x08 || c == 0x0B || (c >= 0x0E && c <= 0x1F) || c == 0x7F || (c >= 0x206A && c <= 0x206F) ||
           c == 0xFEFF || (c >= 0xFFF9 && c <= 0xFFFC);
}

// Printable ASCII, tabs and newlines, without '&': no fixer changes such a segment.
bool nothing_to_fix(std::u32string_view text) {
    for (char32_t c : text)
        if (!((c >= 0x20 && c < 0x7F && c != U'&') || c == U'\t' || c == U'\n')) return false;
    return true;
}

std::u32string fix_segment(std::u32string text, bool unescape_html) {
    if (nothing_to_fix(text)) return text;
    for (int iteration = 0; iteration < kMaxFixIterations; ++iteration) {
        const std::u32string original = text;
        if (unescape_html) text = ftfy_unescape_html(text);
        text = fix_encoding(text);
        text = fix_c1_controls(text);
        text = fix_latin_ligatures(text);
        text = fix_character_width(text);
        text = uncurl_quotes(text);
        text = fix_line_breaks(text);
        text = remove_terminal_escapes(text);
        text = remove_control_chars(text);
        text = nfc(text);
        if (text == original) break;
    }
    return text;
}

}  // namespace

std::u32string fix_latin_ligatures(std::u32string_view text) {
    const auto& map = ligatures();
    std::u32string out;
    out.reserve(text.size());
    for (char32_t c : text) {
        auto it = c >= 0x100 ? map.find(c) : map.end();
        if (it == map.end())
            out.push_back(c);
        else
            out += it->second;
    }
    return out;
}

std::u32string fix_character_width(std::u32string_view text) {
    const auto& map = width_map();
    std::u32string out;
    out.reserve(text.size());
    for (char32_t c : text) {
        auto it = c >= 0x3000 ? map.find(c) : map.end();
        if (it == map.end())
            out.push_back(c);
        else
            out += it->second;
    }
    return out;
}

std::u32string uncurl_quotes(std::u32string_view text) {
    std::u32string out(text);
    for (char32_t& c : out) {
        if (c == 0x02BC || (c >= 0x2018 && c <= 0x201B))
            c = U'\'';
        else if (c >= 0x201C && c <= 0x201F)
            c = U'"';
    }
    return out;
}

std::u32string fix_line_breaks(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char32_t c = text[i];
        if (c == U'\r') {
            out.push_back(U'\n');
            if (i + 1 < text.size() && text[i + 1] == U'\n') ++i;
        } else if (c == 0x2028 || c == 0x2029 || c == 0x85) {
            out.push_back(U'\n');
        } else {
            out.push_back(c);
        }
    }
    return out;
}

std::u32string remove_terminal_escapes(std::u32string_view text) {
    // ANSI_RE: ESC '[' (digit | ';')* letter
    std::u32string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        if (text[i] == 0x1B && i + 1 < text.size() && text[i + 1] == U'[') {
            std::size_t k = i + 2;
            while (k < text.size() && (is_python_digit(text[k]) || text[k] == U';')) ++k;
            if (k < text.size() && (text[k] | 0x20) >= U'a' && (text[k] | 0x20) <= U'z') {
                i = k + 1;
                continue;
            }
        }
        out.push_back(text[i++]);
    }
    return out;
}

std::u32string remove_control_chars(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    for (char32_t c : text)
        if (!is_removed_control(c)) out.push_back(c);
    return out;
}

std::u32string ftfy_fix_text(std::u32string_view text) {
    std::u32string out;
    out.reserve(text.size());
    bool unescape_html = true;  // "auto": off from the first segment that contains '<'
    std::size_t pos    = 0;
    while (pos < text.size()) {
        std::size_t end = text.find(U'\n', pos);
        end             = end == std::u32string_view::npos ? text.size() : end + 1;
        if (end - pos > kMaxDecodeLength) end = pos + kMaxDecodeLength;
        const std::u32string_view segment = text.substr(pos, end - pos);
        if (unescape_html && segment.find(U'<') != std::u32string_view::npos) unescape_html = false;
        out += fix_segment(std::u32string(segment), unescape_html);
        pos = end;
    }
    return out;
}

}  // namespace phasefusion::text
