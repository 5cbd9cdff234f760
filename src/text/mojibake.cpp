#include "text/mojibake.h"

#include <array>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "text/unicode_text.h"

namespace phasefusion::text {
namespace {

// ---------------------------------------------------------------------------------------------
// The single-byte encodings ftfy tries, in its order (chardata.CHARMAP_ENCODINGS).

struct CharmapTable {
    const char* name;
    bool sloppy;  // undefined bytes decode as Latin-1 and byte 1A stands for U+FFFD
    char32_t decode[256];
};

#include "text/charmap_table.inc"

constexpr std::size_t kLatin1       = 0;
constexpr std::size_t kWindows1252  = 1;
constexpr std::size_t kMacRoman     = 7;
constexpr std::size_t kCharmapCount = std::size(kCharmaps);
constexpr int kMaxFixIterations     = 64;  // ftfy loops until nothing changes; a bound for safety
constexpr int kMaxInconsistentDepth = 16;  // nested decode_inconsistent_utf8 recursion

struct CharmapEncoder {
    // The characters bytes 80..FF and 1A decode to (chardata's possible_encoding set), and back.
    std::unordered_map<char32_t, unsigned char> encode;
};

const std::array<CharmapEncoder, kCharmapCount>& encoders() {
    static const auto tables = [] {
        std::array<CharmapEncoder, kCharmapCount> out;
        for (std::size_t e = 0; e < kCharmapCount; ++e) {
            for (int b = 0x80; b < 0x100; ++b)
                out[e].encode.emplace(kCharmaps[e].decode[b], static_cast<unsigned char>(b));
            out[e].encode.emplace(kCharmaps[e].decode[0x1A], static_cast<unsigned char>(0x1A));
        }
        return out;
    }();
    return tables;
}

// possible_encoding() and text.encode(encoding) in one pass.
std::optional<std::string> encode_single_byte(std::u32string_view text, std::size_t e) {
    const auto& map = encoders()[e].encode;
    std::string out;
    out.reserve(text.size());
    for (char32_t c : text) {
        if (c < 0x80 && c != 0x1A) {
            out.push_back(static_cast<char>(c));
            continue;
        }
        auto it = map.find(c);
        if (it == map.end()) return std::nullopt;
        out.push_back(static_cast<char>(it->second));
    }
    return out;
}

bool is_ascii(std::u32string_view text) {
    for (char32_t c : text)
        if (c >= 0x80) return false;
    return true;
}

// ---------------------------------------------------------------------------------------------
// badness.py: categories of the characters that occur in UTF-8 mojibake.

enum Category : std::uint32_t {
    kCommon      = 1u << 0,
    kC1          = 1u << 1,
    kBad         = 1u << 2,
    kLaw         = 1u << 3,
    kCurrency    = 1u << 4,
    kStartPunct  = 1u << 5,
    kEndPunct    = 1u << 6,
    kNumeric     = 1u << 7,
    kKaomoji     = 1u << 8,
    kUpperAcc    = 1u << 9,
    kLowerAcc    = 1u << 10,
    kUpperCommon = 1u << 11,
    kLowerCommon = 1u << 12,
    kBox         = 1u << 13,
    // chardata.UTF8_CLUES, for UTF8_DETECTOR_RE (letters that stand for UTF-8 lead and
    // continuation bytes); the space, a continuation for U+A0, is handled apart.
    kFirstOf2Clue           = 1u << 14,
    kFirstOf3Clue           = 1u << 15,
    kFirstOf4Clue           = 1u << 16,
    kContinuationClue       = 1u << 17,
    kContinuationStrictClue = 1u << 18,
};

struct Range {
    char32_t first, last;
};

constexpr std::u32string_view kFirstOf2 =
    U"\u00C2\u00C3\u00C4\u00C5\u00C6\u00C7\u00C8\u00C9\u00CA\u00CB\u00CC\u00CD\u00CE\u00CF\u00D0\u00D1"
    U"\u00D2\u00D3\u00D4\u00D5\u00D6\u00D7\u00D8\u00D9\u00DA\u00DB\u00DC\u00DD\u00DE\u00DF\u0102\u0106"
    U"\u010C\u010E\u0110\u0118\u011A\u011E\u0130\u0139\u0143\u0147\u0150\u0158\u015E\u0162\u016E\u0170"
    U"\u0392\u0393\u0394\u0395\u0396\u0397\u0398\u0399\u039A\u039B\u039C\u039D\u039E\u039F\u03A0\u03A1"
    U"\u03A3\u03A4\u03A5\u03A6\u03A7\u03A8\u03A9\u03AA\u03AB\u03AC\u03AD\u03AE\u03AF\u0412\u0413\u0414"
    U"\u0415\u0416\u0417\u0418\u0419\u041A\u041B\u041C\u041D\u041E\u041F\u0420\u0421\u0422\u0423\u0424"
    U"\u0425\u0426\u0427\u0428\u0429\u042A\u042B\u042C\u042D\u042E\u042F";
constexpr std::u32string_view kFirstOf3 =
    U"\u00E0\u00E1\u00E2\u00E3\u00E4\u00E5\u00E6\u00E7\u00E8\u00E9\u00EA\u00EB\u00EC\u00ED\u00EE\u00EF"
    U"\u0103\u0107\u010D\u010F\u0119\u011B\u013A\u0155\u03B0\u03B1\u03B2\u03B3\u03B4\u03B5\u03B6\u03B7"
    U"\u03B8\u03B9\u03BA\u03BB\u03BC\u03BD\u03BE\u03BF\u0430\u0431\u0432\u0433\u0434\u0435\u0436\u0437"
    U"\u0438\u0439\u043A\u043B\u043C\u043D\u043E\u043F";
constexpr std::u32string_view kFirstOf4 = U"\u00F0\u00F3\u0111\u011F\u03C0\u03C3\u0440\u0443";
// Letters that decode to bytes 80..BF in some Latin-1-like encoding (besides U+0080..U+00BF).
constexpr std::u32string_view kContinuationLetters =
    U"\u0104\u0105\u013D\u013E\u0141\u0142\u0152\u0153\u015A\u015B\u015E\u015F\u0160\u0161\u0164\u0165"
    U"\u0178\u0179\u017A\u017B\u017C\u017D\u017E\u0192\u02C6\u02C7\u02D8\u02DB\u02DC\u02DD\u0384\u0385"
    U"\u0386\u0388\u0389\u038A\u038C\u038E\u038F\u0401\u0402\u0403\u0404\u0405\u0406\u0407\u0408\u0409"
    U"\u040A\u040B\u040C\u040E\u040F\u0451\u0452\u0453\u0454\u0455\u0456\u0457\u0458\u0459\u045A\u045B"
    U"\u045C\u045E\u045F\u0490\u0491";
// Punctuation that decodes to bytes 80..BF; the strict set leaves out dashes, quotes, ellipses
// and the space (which may stand for U+A0).
constexpr std::u32string_view kContinuationPunct =
    U"\u2013\u2014\u2015\u2018\u2019\u201A\u201C\u201D\u201E\u2020\u2021\u2022\u2026\u2030\u2039\u203A"
    U"\u20AC\u2116\u2122 ";
constexpr std::u32string_view kContinuationStrictPunct =
    U"\u2020\u2021\u2022\u2030\u2039\u203A\u20AC\u2116\u2122";

// Every categorised character is below U+2600 except U+F8FF, U+FB01, U+FB02 and U+FFFD: a flat
// table below kFlatLimit (this runs for every character of every caption) and a few checks above.
constexpr char32_t kFlatLimit = 0x2600;

struct CategoryTable {
    std::vector<std::uint32_t> flat = std::vector<std::uint32_t>(kFlatLimit, 0);
    std::unordered_map<char32_t, std::uint32_t> high;
};

const CategoryTable& category_table() {
    static const auto table = [] {
        CategoryTable t;
        std::unordered_map<char32_t, std::uint32_t> m;
        const auto add = [&](std::uint32_t cat, std::initializer_list<Range> ranges) {
            for (const Range& r : ranges)
                for (char32_t c = r.first; c <= r.last; ++c) m[c] |= cat;
        };
        add(kCommon, {{0xA0, 0xA0},
                      {0xAD, 0xAD},
                      {0xB7, 0xB7},
                      {0xB4, 0xB4},
                      {0x2013, 0x2015},
                      {0x2026, 0x2026},
                      {0x2019, 0x2019}});
        add(kC1, {{0x80, 0x9F}});
        add(kBad, {{0xA6, 0xA6},
                   {0xA4, 0xA4},
                   {0xA8, 0xA8},
                   {0xAC, 0xAC},
                   {0xAF, 0xAF},
                   {0xB8, 0xB8},
                   {0x192, 0x192},
                   {0x2C6, 0x2C7},
                   {0x2D8, 0x2D8},
                   {0x2DB, 0x2DC},
                   {0x2020, 0x2021},
                   {0x2030, 0x2030},
                   {0x2310, 0x2310},
                   {0x25CA, 0x25CA},
                   {0xFFFD, 0xFFFD},
                   {0xAA, 0xAA},
                   {0xBA, 0xBA}});
        add(kLaw, {{0xB6, 0xB6}, {0xA7, 0xA7}});
        add(kCurrency, {{0xA2, 0xA3}, {0xA5, 0xA5}, {0x20A7, 0x20A7}, {0x20AC, 0x20AC}});
        add(kStartPunct, {{0xA1, 0xA1},
                          {0xAB, 0xAB},
                          {0xBF, 0xBF},
                          {0xA9, 0xA9},
                          {0x384, 0x385},
                          {0x2018, 0x2018},
                          {0x201A, 0x201A},
                          {0x201C, 0x201C},
                          {0x201E, 0x201E},
                          {0x2022, 0x2022},
                          {0x2039, 0x2039},
                          {0xF8FF, 0xF8FF}});
        add(kEndPunct, {{0xAE, 0xAE},
                        {0xBB, 0xBB},
                        {0x2DD, 0x2DD},
                        {0x201D, 0x201D},
                        {0x203A, 0x203A},
                        {0x2122, 0x2122}});
        add(kNumeric,
            {{0xB2, 0xB3},     {0xB9, 0xB9},     {0xB1, 0xB1},     {0xBC, 0xBE},     {0xD7, 0xD7},
             {0xB5, 0xB5},     {0xF7, 0xF7},     {0x2044, 0x2044}, {0x2202, 0x2202}, {0x2206, 0x2206},
             {0x220F, 0x220F}, {0x2211, 0x2211}, {0x221A, 0x221A}, {0x221E, 0x221E}, {0x2229, 0x2229},
             {0x222B, 0x222B}, {0x2248, 0x2248}, {0x2260, 0x2261}, {0x2264, 0x2265}, {0x2116, 0x2116}});
        add(kKaomoji, {{0xD2, 0xD6},
                       {0xD9, 0xDC},
                       {0xF2, 0xF6},
                       {0xF8, 0xFC},
                       {0x150, 0x150},
                       {0x14C, 0x14C},
                       {0x16A, 0x16A},
                       {0x172, 0x172},
                       {0xB0, 0xB0}});
        add(kUpperAcc,
            {{0xC0, 0xD1},   {0xD8, 0xD8},   {0xDC, 0xDD},   {0x102, 0x102}, {0x100, 0x100}, {0x104, 0x104},
             {0x106, 0x106}, {0x10C, 0x10C}, {0x10E, 0x10E}, {0x110, 0x110}, {0x118, 0x118}, {0x11A, 0x11A},
             {0x112, 0x112}, {0x116, 0x116}, {0x11E, 0x11E}, {0x122, 0x122}, {0x130, 0x130}, {0x12A, 0x12A},
             {0x136, 0x136}, {0x139, 0x139}, {0x13D, 0x13D}, {0x141, 0x141}, {0x13B, 0x13B}, {0x143, 0x143},
             {0x147, 0x147}, {0x145, 0x145}, {0x152, 0x152}, {0x158, 0x158}, {0x15A, 0x15A}, {0x15E, 0x15E},
             {0x160, 0x160}, {0x162, 0x162}, {0x164, 0x164}, {0x16E, 0x16E}, {0x170, 0x170}, {0x178, 0x179},
             {0x17B, 0x17B}, {0x17D, 0x17D}, {0x490, 0x490}});
        add(kLowerAcc,
            {{0xDF, 0xDF},   {0xE0, 0xF1},   {0x103, 0x103}, {0x105, 0x105},  {0x101, 0x101}, {0x107, 0x107},
             {0x10D, 0x10D}, {0x10F, 0x10F}, {0x111, 0x111}, {0x119, 0x119},  {0x11B, 0x11B}, {0x113, 0x113},
             {0x117, 0x117}, {0x11F, 0x11F}, {0x123, 0x123}, {0x12F, 0x12F},  {0x12B, 0x12B}, {0x137, 0x137},
             {0x13A, 0x13A}, {0x13E, 0x13E}, {0x142, 0x142}, {0x13C, 0x13C},  {0x153, 0x153}, {0x155, 0x155},
             {0x15B, 0x15B}, {0x15F, 0x15F}, {0x161, 0x161}, {0x165, 0x165},  {0xFC, 0xFC},   {0x17A, 0x17A},
             {0x17C, 0x17C}, {0x17E, 0x17E}, {0x491, 0x491}, {0xFB01, 0xFB02}});
        add(kUpperCommon, {{0xDE, 0xDE},
                           {0x391, 0x3A9},
                           {0x386, 0x386},
                           {0x388, 0x38A},
                           {0x38C, 0x38C},
                           {0x38E, 0x38F},
                           {0x3AA, 0x3AB},
                           {0x401, 0x42F}});
        add(kLowerCommon, {{0x3B1, 0x3C9}, {0x3AC, 0x3B0}, {0x430, 0x45F}});
        add(kBox, {{0x2502, 0x2502},
                   {0x250C, 0x250C},
                   {0x2510, 0x2510},
                   {0x2518, 0x2518},
                   {0x251C, 0x251C},
                   {0x2524, 0x2524},
                   {0x252C, 0x252C},
                   {0x253C, 0x253C},
                   {0x2550, 0x256C},
                   {0x2580, 0x2580},
                   {0x2584, 0x2584},
                   {0x2588, 0x2588},
                   {0x258C, 0x258C},
                   {0x2590, 0x2593}});
        const auto add_all = [&](std::uint32_t cat, std::u32string_view chars) {
            for (char32_t c : chars) m[c] |= cat;
        };
        add_all(kFirstOf2Clue, kFirstOf2);
        add_all(kFirstOf3Clue, kFirstOf3);
        add_all(kFirstOf4Clue, kFirstOf4);
        add(kContinuationClue | kContinuationStrictClue, {{0x80, 0xBF}});
        add_all(kContinuationClue | kContinuationStrictClue, kContinuationLetters);
        add_all(kContinuationClue, kContinuationPunct.substr(0, kContinuationPunct.size() - 1));  // not ' '
        add_all(kContinuationStrictClue, kContinuationStrictPunct);
        for (const auto& [c, cat] : m) {
            if (c < kFlatLimit)
                t.flat[c] = cat;
            else
                t.high[c] = cat;
        }
        return t;
    }();
    return table;
}

std::uint32_t category(char32_t c) {
    if (c < 0x80) return 0;
    const CategoryTable& t = category_table();
    if (c < kFlatLimit) return t.flat[c];
    if (c < 0xF8FF) return 0;
    auto it = t.high.find(c);
    return it == t.high.end() ? 0 : it->second;
}

bool one_of(char32_t c, std::u32string_view set) {
    return set.find(c) != std::u32string_view::npos;
}
bool is_ascii_letter(char32_t c) {
    return (c | 0x20) >= 'a' && (c | 0x20) <= 'z';
}
bool is_ascii_lower(char32_t c) {
    return c >= 'a' && c <= 'z';
}

// One of BADNESS_RE's alternatives matches at position i of t.
bool bad_at(std::u32string_view t, std::size_t i) {
    const std::size_t n = t.size();
    const auto at       = [&](std::size_t k) -> char32_t { return i + k < n ? t[i + k] : 0xFFFFFFFFu; };
    const auto cat      = [&](std::size_t k) -> std::uint32_t { return i + k < n ? category(t[i + k]) : 0; };
    const auto is       = [&](std::size_t k, std::uint32_t mask) { return (cat(k) & mask) != 0; };
    const char32_t c0   = t[i];
    constexpr std::uint32_t kMany =
        kLowerAcc | kUpperAcc | kBox | kStartPunct | kEndPunct | kCurrency | kNumeric | kLaw;
    // Fast exit: every alternative starts with a categorised character, or with an ASCII letter,
    // one of ".,?!" or a space that a categorised character (or a space, then one) follows.
    constexpr std::uint32_t kBadness = kFirstOf2Clue - 1;  // the badness.py categories
    if ((category(c0) & kBadness) == 0) {
        const bool starter = c0 < 0x80 ? is_ascii_letter(c0) || one_of(c0, U".,?!") || is_python_space(c0)
                                       : is_python_space(c0);
        if (!starter || i + 1 >= n || ((category(t[i + 1]) & kBadness) == 0 && !is_python_space(t[i + 1])))
            return false;
    }

    if (is(0, kC1)) return true;
    if (is(0, kBad | kMany) && is(1, kBad)) return true;
    if (is_ascii_letter(c0) && is(1, kLowerCommon | kUpperCommon) && is(2, kBad)) return true;
    if (is(0, kBad) && is(1, kMany)) return true;
    if (is(0, kLowerAcc | kLowerCommon | kBox | kEndPunct | kCurrency | kNumeric) && is(1, kUpperAcc))
        return true;
    if (is(0, kBox | kEndPunct | kCurrency | kNumeric) && is(1, kLowerAcc)) return true;
    if (is(0, kLowerAcc | kBox | kEndPunct) && is(1, kCurrency)) return true;
    if (is_python_space(c0) && is(1, kUpperAcc) && is(2, kCurrency)) return true;
    if (is(0, kUpperAcc | kBox) && is(1, kNumeric | kLaw)) return true;
    if (is(0, kLowerAcc | kUpperAcc | kBox | kCurrency | kEndPunct) && is(1, kStartPunct) && is(2, kNumeric))
        return true;
    if (is(0, kLowerAcc | kUpperAcc | kCurrency | kNumeric | kBox | kLaw) && is(1, kEndPunct) &&
        is(2, kStartPunct))
        return true;
    if (is(0, kCurrency | kNumeric | kBox) && is(1, kStartPunct)) return true;
    if (is_ascii_lower(c0) && is(1, kUpperAcc) && is(2, kStartPunct | kCurrency)) return true;
    if (is(0, kBox) && is(1, kKaomoji)) return true;
    if (is(0, kLowerAcc | kUpperAcc | kCurrency | kNumeric | kStartPunct | kEndPunct | kLaw) && is(1, kBox))
        return true;
    if (is(0, kBox) && is(1, kEndPunct)) return true;
    if (is(0, kLowerAcc | kUpperAcc) && is(1, kStartPunct | kEndPunct) && i + 2 < n && is_python_word(at(2)))
        return true;
    // The ligature oe when not followed by an unaccented Latin letter.
    if ((c0 == U'\u0152' || c0 == U'\u0153') && i + 1 < n && !is_ascii_letter(at(1))) return true;
    // Degree signs after capital letters.
    if (is(0, kUpperAcc) && at(1) == U'\u00B0') return true;
    // Common Windows-1252 2-character mojibake.
    if (one_of(c0, U"\u00C2\u00C3\u00CE\u00D0") && i + 1 < n &&
        (one_of(at(1),
                U"\u20AC\u0153\u0160\u0161\u00A2\u00A3\u0178\u017E\u00A0\u00AD\u00AE\u00A9\u00B0\u00B7"
                U"\u00BB\u2013\u2014\u00B4") ||
         is(1, kStartPunct | kEndPunct)))
        return true;
    if (c0 == U'\u00D7' && (at(1) == U'\u00B2' || at(1) == U'\u00B3')) return true;
    // Windows-1252 mojibake of Arabic words: four characters.
    {
        const auto arabic_second = [&](std::size_t k) {
            return i + k < n && (is(k, kCommon | kCurrency | kBad | kNumeric | kStartPunct) ||
                                 one_of(at(k), U"\u0178\u0160\u00AE\u00B0\u00B5\u00BB"));
        };
        const auto arabic_first = [&](std::size_t k) { return at(k) == U'\u00D8' || at(k) == U'\u00D9'; };
        if (arabic_first(0) && arabic_second(1) && arabic_first(2) && arabic_second(3)) return true;
    }
    if (c0 == U'\u00E0' && i + 1 < n && one_of(at(1), U"\u00B2\u00B5\u00B9\u00BC\u00BD\u00BE")) return true;
    // MacRoman mojibake.
    if (c0 == U'\u221A' && i + 1 < n &&
        one_of(at(1), U"\u00B1\u2202\u2020\u2260\u00AE\u2122\u00B4\u2264\u2265\u00A5\u00B5\u00F8"))
        return true;
    if (c0 == U'\u2248' && (at(1) == U'\u00B0' || at(1) == U'\u00A2')) return true;
    if (c0 == U'\u201A' && at(1) == U'\u00C4' && i + 2 < n &&
        one_of(at(2), U"\u00EC\u00EE\u00EF\u00F2\u00F4\u00FA\u00F9\u00FB\u2020\u00B0\u00A2\u03C0"))
        return true;
    if (c0 == U'\u201A' && (at(1) == U'\u00E2' || at(1) == U'\u00F3') && i + 2 < n &&
        one_of(at(2), U"\u00E0\u00E4\u00B0\u00EA"))
        return true;
    // Windows-1251 mojibake.
    if (c0 == U'\u0432' && at(1) == U'\u0402') return true;
    {
        constexpr std::u32string_view kVGRS = U"\u0412\u0413\u0420\u0421";
        if (one_of(c0, kVGRS) && i + 2 < n &&
            (is(1, kC1 | kBad | kStartPunct | kEndPunct | kCurrency) || at(1) == U'\u00B0' ||
             at(1) == U'\u00B5') &&
            one_of(at(2), kVGRS))
            return true;
    }
    if (c0 == U'\u0413' && at(1) == U'\u045E' && at(2) == U'\u0412' && at(3) == U'\u0402' &&
        at(4) == U'\u0412' && i + 6 < n && at(5) != U'\n' && (is_ascii_letter(at(6)) || at(6) == U' '))
        return true;
    // Windows-1252 encodings of a-grave and a-acute, and of U+A0 itself.
    if (c0 == U'\u00C3' && (at(1) == U'\u00A0' || at(1) == U'\u00A1')) return true;
    if (is_ascii_lower(c0)) {
        const auto a_hat_space = [&](std::size_t k) {
            return (at(k) == U'\u00C3' || at(k) == U'\u00C2') && at(k + 1) == U' ';
        };
        if (a_hat_space(1) || (i + 1 < n && is_python_space(at(1)) && a_hat_space(2))) return true;
    }
    if (i == 0 && (c0 == U'\u00C3' || c0 == U'\u00C2') && at(1) == U' ') return true;
    // A-circumflex standing for itself before common punctuation.
    if ((one_of(c0, U".,?!") || is_ascii_lower(c0) || is(0, kEndPunct)) && at(1) == U'\u00C2' && i + 2 < n &&
        (at(2) == U' ' || is(2, kStartPunct | kEndPunct)))
        return true;
    // Windows-1253 mojibake.
    if (c0 == U'\u03B2' && at(1) == U'\u20AC' && i + 2 < n &&
        one_of(at(2), U"\u2122\u00A0\u0386\u00AD\u00AE\u00B0"))
        return true;
    {
        constexpr std::u32string_view kGreek = U"\u0392\u0393\u039E\u039F";
        if (one_of(c0, kGreek) && i + 2 < n &&
            (is(1, kC1 | kBad | kStartPunct | kEndPunct | kCurrency) || at(1) == U'\u00B0') &&
            one_of(at(2), kGreek))
            return true;
    }
    // Windows-1257 mojibake.
    if (c0 == U'\u0101' && at(1) == U'\u20AC') return true;
    return false;
}

// ---------------------------------------------------------------------------------------------
// chardata.UTF8_CLUES and UTF8_DETECTOR_RE: runs of characters that look like UTF-8 bytes.

bool is_continuation(char32_t c) {
    return c == U' ' || (category(c) & kContinuationClue) != 0;
}
bool is_continuation_strict(char32_t c) {
    return (category(c) & kContinuationStrictClue) != 0;
}

// Length of UTF8_DETECTOR_RE's match at i (0 = none). The three branches start with disjoint
// letters, so the greedy repetition needs no backtracking.
std::size_t utf8_detector_match(std::u32string_view t, std::size_t i) {
    if (i > 0 && is_continuation_strict(t[i - 1])) return 0;
    std::size_t p = i;
    while (p < t.size()) {
        const std::uint32_t cat = category(t[p]);
        const std::size_t need  = (cat & kFirstOf2Clue)   ? 1
                                  : (cat & kFirstOf3Clue) ? 2
                                  : (cat & kFirstOf4Clue) ? 3
                                                          : 0;
        if (need == 0) break;
        bool ok = true;
        for (std::size_t k = 1; ok && k <= need; ++k) ok = p + k < t.size() && is_continuation(t[p + k]);
        if (!ok) break;
        p += need + 1;
    }
    return p - i;
}

// ---------------------------------------------------------------------------------------------
// Byte-level transcoders (fixes.restore_byte_a0, fixes.replace_lossy_sequences).

bool in(unsigned char b, unsigned char lo, unsigned char hi) {
    return b >= lo && b <= hi;
}
// [\x80-\x84\x86-\x9f\xa1-\xbf]: a continuation byte other than 85 and A0.
bool cont_not_85_a0(unsigned char b) {
    return in(b, 0x80, 0xBF) && b != 0x85 && b != 0xA0;
}

// ALTERED_UTF8_RE at i: length of the match, 0 if none (alternatives in the regex's order).
std::size_t altered_utf8_match(const std::string& s, std::size_t i) {
    const auto b = [&](std::size_t k) -> int {
        return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : -1;
    };
    const auto is  = [&](std::size_t k, int v) { return b(k) == v; };
    const auto cnt = [&](std::size_t k) {
        return b(k) >= 0 && in(static_cast<unsigned char>(b(k)), 0x80, 0xBF);
    };
    const auto c2 = [&](std::size_t k) {
        return b(k) >= 0 && cont_not_85_a0(static_cast<unsigned char>(b(k)));
    };
    const int b0 = b(0);
    if ((b0 == 0xC2 || b0 == 0xC3 || b0 == 0xC5 || b0 == 0xCE || b0 == 0xD0 || b0 == 0xD9) && is(1, ' '))
        return 2;
    if ((b0 == 0xE2 || b0 == 0xE3) && is(1, ' ') && c2(2)) return 3;
    if (b0 >= 0xE0 && b0 <= 0xE3 && c2(1) && is(2, ' ')) return 3;
    if (b0 == 0xF0) {
        if (is(1, ' ') && cnt(2) && cnt(3)) return 4;
        if (cnt(1) && is(2, ' ') && cnt(3)) return 4;
        if (cnt(1) && cnt(2) && is(3, ' ')) return 4;
    }
    return 0;
}

bool altered_utf8_search(const std::string& s) {
    for (std::size_t i = 0; i < s.size(); ++i)
        if (altered_utf8_match(s, i)) return true;
    return false;
}

std::string restore_byte_a0(const std::string& in_bytes) {
    // A_GRAVE_WORD_RE: "\xc3 " not followed by " ", "quele", "quela", "quilo" or "s " keeps its
    // space and gets the A0 back ("Ã la" is "à la", not "àla").
    std::string s;
    s.reserve(in_bytes.size() + 8);
    for (std::size_t i = 0; i < in_bytes.size(); ++i) {
        if (static_cast<unsigned char>(in_bytes[i]) == 0xC3 && i + 1 < in_bytes.size() &&
            in_bytes[i + 1] == ' ') {
            const std::string_view rest = std::string_view(in_bytes).substr(i + 2);
            const bool exception        = rest.starts_with(" ") || rest.starts_with("quele") ||
                                   rest.starts_with("quela") || rest.starts_with("quilo") ||
                                   rest.starts_with("s ");
            if (!exception) {
                s += "\xC3\xA0 ";
                ++i;
                continue;
            }
        }
        s.push_back(in_bytes[i]);
    }
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t len = altered_utf8_match(s, i);
        if (len == 0) {
            out.push_back(s[i++]);
            continue;
        }
        for (std::size_t k = 0; k < len; ++k) out.push_back(s[i + k] == ' ' ? '\xA0' : s[i + k]);
        i += len;
    }
    return out;
}

// LOSSY_UTF8_RE at i: UTF-8 sequences where byte 1A (a lost byte) or, once, '?' replaced
// continuation bytes; a bare 1A too.
std::size_t lossy_utf8_match(const std::string& s, std::size_t i) {
    const auto b = [&](std::size_t k) -> int {
        return i + k < s.size() ? static_cast<unsigned char>(s[i + k]) : -1;
    };
    const auto sub  = [&](std::size_t k) { return b(k) == 0x1A; };
    const auto subq = [&](std::size_t k) { return b(k) == 0x1A || b(k) == '?'; };
    const auto subc = [&](std::size_t k) { return b(k) == 0x1A || (b(k) >= 0x80 && b(k) <= 0xBF); };
    const auto any  = [&](std::size_t k) { return subq(k) || (b(k) >= 0x80 && b(k) <= 0xBF); };
    const int b0    = b(0);
    if (b0 >= 0xC2 && b0 <= 0xDF && sub(1)) return 2;
    if ((b0 == 0xC2 || b0 == 0xC3) && b(1) == '?') return 2;
    if (b0 == 0xED) {
        const bool hi1 = b(1) >= 0xA0 && b(1) <= 0xAF;
        const bool lo4 = b(3) == 0xED && b(4) >= 0xB0 && b(4) <= 0xBF;
        if (hi1 && subq(2) && lo4 && any(5)) return 6;
        if (hi1 && any(2) && lo4 && subq(5)) return 6;
    }
    if (b0 >= 0xE0 && b0 <= 0xEF) {
        if (subq(1) && subc(2)) return 3;
        if (subc(1) && subq(2)) return 3;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
        if (subq(1) && subc(2) && subc(3)) return 4;
        if (subc(1) && subq(2) && subc(3)) return 4;
        if (subc(1) && subc(2) && subq(3)) return 4;
    }
    if (b0 == 0x1A) return 1;
    return 0;
}

std::string replace_lossy_sequences(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t len = lossy_utf8_match(s, i);
        if (len == 0) {
            out.push_back(s[i++]);
            continue;
        }
        out += "\xEF\xBF\xBD";
        i += len;
    }
    return out;
}

// ftfy's "utf-8-variants" codec: UTF-8 plus CESU-8 surrogate pairs and Java's C0 80 for U+0000.
std::optional<std::u32string> decode_utf8_variants(const std::string& s) {
    std::u32string out;
    std::size_t run_start = 0;
    const auto flush      = [&](std::size_t end) {
        auto part = decode_utf8_strict(std::string_view(s).substr(run_start, end - run_start));
        if (!part) return false;
        out += *part;
        return true;
    };
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    for (std::size_t i = 0; i < s.size();) {
        if (b(i) == 0xC0 && i + 1 < s.size() && b(i + 1) == 0x80) {
            if (!flush(i)) return std::nullopt;
            out.push_back(U'\0');
            i += 2;
            run_start = i;
        } else if (b(i) == 0xED && i + 5 < s.size() && in(b(i + 1), 0xA0, 0xAF) && in(b(i + 2), 0x80, 0xBF) &&
                   b(i + 3) == 0xED && in(b(i + 4), 0xB0, 0xBF) && in(b(i + 5), 0x80, 0xBF)) {
            if (!flush(i)) return std::nullopt;
            const char32_t cp = (char32_t(b(i + 1) & 0x0F) << 16) + (char32_t(b(i + 2) & 0x3F) << 10) +
                                (char32_t(b(i + 4) & 0x0F) << 6) + char32_t(b(i + 5) & 0x3F) + 0x10000;
            out.push_back(cp);
            i += 6;
            run_start = i;
        } else {
            ++i;
        }
    }
    if (!flush(s.size())) return std::nullopt;
    return out;
}

std::optional<std::u32string> decode_utf8_like(const std::string& bytes) {
    if (bytes.find('\xED') != std::string::npos || bytes.find('\xC0') != std::string::npos)
        return decode_utf8_variants(bytes);
    return decode_utf8_strict(bytes);
}

std::u32string fix_encoding_impl(std::u32string_view text, int depth);

// fixes.decode_inconsistent_utf8: fix each UTF-8-looking run that is bad on its own.
std::u32string decode_inconsistent_utf8(std::u32string_view text, int depth) {
    std::u32string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t len = utf8_detector_match(text, i);
        if (len == 0) {
            out.push_back(text[i++]);
            continue;
        }
        const std::u32string_view run = text.substr(i, len);
        if (run.size() < text.size() && is_mojibake(run) && depth < kMaxInconsistentDepth)
            out += fix_encoding_impl(run, depth + 1);
        else
            out += run;
        i += len;
    }
    return out;
}

bool utf8_detector_search(std::u32string_view text) {
    for (std::size_t i = 0; i < text.size(); ++i)
        if (utf8_detector_match(text, i)) return true;
    return false;
}

bool has_c1(std::u32string_view text) {
    for (char32_t c : text)
        if (c >= 0x80 && c <= 0x9F) return true;
    return false;
}

// _fix_encoding_one_step_and_explain.
std::u32string fix_encoding_step(std::u32string_view text, int depth) {
    if (text.empty() || is_ascii(text) || !is_mojibake(text)) return std::u32string(text);
    bool latin1_possible = false;
    for (std::size_t e = 0; e < kCharmapCount; ++e) {
        std::optional<std::string> encoded = encode_single_byte(text, e);
        if (!encoded) continue;
        if (e == kLatin1) latin1_possible = true;
        std::string bytes = std::move(*encoded);
        // Don't restore A0 in MacRoman, where it would match an en dash followed by a space.
        if (e != kMacRoman && altered_utf8_search(bytes)) bytes = restore_byte_a0(bytes);
        if (kCharmaps[e].sloppy) bytes = replace_lossy_sequences(bytes);
        if (auto decoded = decode_utf8_like(bytes)) return std::move(*decoded);
    }
    if (utf8_detector_search(text)) {
        std::u32string fixed = decode_inconsistent_utf8(text, depth);
        if (fixed != text) return fixed;
    }
    // Latin-1 that was meant as Windows-1252 (C1 controls nobody wants), when it decodes strictly.
    if (latin1_possible) {
        std::u32string fixed;
        fixed.reserve(text.size());
        bool ok = true;
        for (char32_t c : text) {
            const char32_t d = c < 0x100 ? kCharmaps[kWindows1252].decode[c] : c;
            // Strict windows-1252 leaves 81, 8D, 8F, 90 and 9D undefined (the sloppy table keeps them).
            if (c >= 0x80 && c <= 0x9F && d == c) {
                ok = false;
                break;
            }
            fixed.push_back(c == 0x1A ? c : d);
        }
        if (ok && fixed != text) return fixed;
    }
    if (has_c1(text)) return fix_c1_controls(text);
    return std::u32string(text);
}

std::u32string fix_encoding_impl(std::u32string_view text, int depth) {
    std::u32string current(text);
    for (int iteration = 0; iteration < kMaxFixIterations; ++iteration) {
        std::u32string next = fix_encoding_step(current, depth);
        if (next == current) break;
        current = std::move(next);
    }
    return current;
}

}  // namespace

bool is_mojibake(std::u32string_view text) {
    for (std::size_t i = 0; i < text.size(); ++i)
        if (bad_at(text, i)) return true;
    return false;
}

std::u32string fix_encoding(std::u32string_view text) {
    return fix_encoding_impl(text, 0);
}

std::u32string fix_c1_controls(std::u32string_view text) {
    std::u32string out(text);
    for (char32_t& c : out)
        if (c >= 0x80 && c <= 0x9F) c = kCharmaps[kWindows1252].decode[c];
    return out;
}

}  // namespace phasefusion::text
