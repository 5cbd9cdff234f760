#include "text/unicode_text.h"

#include <unicode/locid.h>
#include <unicode/normalizer2.h>
#include <unicode/uchar.h>
#include <unicode/unistr.h>

#include <memory>

#include "core/error.h"

namespace phasefusion::text {
namespace {

// Length of the UTF-8 sequence at bytes[i] if it is well formed (Python's rules), else 0.
std::size_t valid_sequence_length(std::string_view bytes, std::size_t i, char32_t& out) {
    const auto b           = [&](std::size_t k) { return static_cast<unsigned char>(bytes[i + k]); };
    const std::size_t left = bytes.size() - i;
    const unsigned char b0 = b(0);
    if (b0 < 0x80) {
        out = b0;
        return 1;
    }
    const auto cont = [&](std::size_t k) { return k < left && (b(k) & 0xC0) == 0x80; };
    if (b0 >= 0xC2 && b0 <= 0xDF) {
        if (!cont(1)) return 0;
        out = (char32_t{b0} & 0x1F) << 6 | (b(1) & 0x3F);
        return 2;
    }
    if (b0 >= 0xE0 && b0 <= 0xEF) {
        if (!cont(1) || !cont(2)) return 0;
        if (b0 == 0xE0 && b(1) < 0xA0) return 0;   // overlong
        if (b0 == 0xED && b(1) >= 0xA0) return 0;  // surrogate
        out = (char32_t{b0} & 0x0F) << 12 | char32_t(b(1) & 0x3F) << 6 | (b(2) & 0x3F);
        return 3;
    }
    if (b0 >= 0xF0 && b0 <= 0xF4) {
        if (!cont(1) || !cont(2) || !cont(3)) return 0;
        if (b0 == 0xF0 && b(1) < 0x90) return 0;   // overlong
        if (b0 == 0xF4 && b(1) >= 0x90) return 0;  // above U+10FFFF
        out = (char32_t{b0} & 0x07) << 18 | char32_t(b(1) & 0x3F) << 12 | char32_t(b(2) & 0x3F) << 6 |
              (b(3) & 0x3F);
        return 4;
    }
    return 0;
}

icu::UnicodeString to_icu(std::u32string_view text) {
    return icu::UnicodeString::fromUTF32(reinterpret_cast<const UChar32*>(text.data()),
                                         static_cast<int32_t>(text.size()));
}

std::u32string from_icu(const icu::UnicodeString& s) {
    std::u32string out;
    out.reserve(static_cast<std::size_t>(s.length()));
    for (int32_t i = 0; i < s.length();) {
        const UChar32 c = s.char32At(i);
        out.push_back(static_cast<char32_t>(c));
        i += U16_LENGTH(c);
    }
    return out;
}

std::u32string normalize(std::u32string_view text, const icu::Normalizer2* (*instance)(UErrorCode&)) {
    UErrorCode status            = U_ZERO_ERROR;
    const icu::Normalizer2* norm = instance(status);
    PF_CHECK(U_SUCCESS(status), "ICU normalizer: {}", u_errorName(status));
    const icu::UnicodeString in = to_icu(text);
    if (norm->isNormalized(in, status) && U_SUCCESS(status)) return std::u32string(text);
    status                 = U_ZERO_ERROR;
    icu::UnicodeString out = norm->normalize(in, status);
    PF_CHECK(U_SUCCESS(status), "ICU normalize: {}", u_errorName(status));
    return from_icu(out);
}

}  // namespace

std::u32string decode_utf8_lossy(std::string_view bytes) {
    std::u32string out;
    out.reserve(bytes.size());
    for (std::size_t i = 0; i < bytes.size();) {
        char32_t c            = 0;
        const std::size_t len = valid_sequence_length(bytes, i, c);
        if (len == 0) {
            out.push_back(U'\uFFFD');
            ++i;
        } else {
            out.push_back(c);
            i += len;
        }
    }
    return out;
}

std::optional<std::u32string> decode_utf8_strict(std::string_view bytes) {
    std::u32string out;
    out.reserve(bytes.size());
    for (std::size_t i = 0; i < bytes.size();) {
        char32_t c            = 0;
        const std::size_t len = valid_sequence_length(bytes, i, c);
        if (len == 0) return std::nullopt;
        out.push_back(c);
        i += len;
    }
    return out;
}

std::string encode_utf8(std::u32string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char32_t c : text) {
        if (c >= 0xD800 && c <= 0xDFFF) c = 0xFFFD;  // never produced here; keep the output valid
        if (c < 0x80) {
            out.push_back(static_cast<char>(c));
        } else if (c < 0x800) {
            out.push_back(static_cast<char>(0xC0 | (c >> 6)));
            out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
        } else if (c < 0x10000) {
            out.push_back(static_cast<char>(0xE0 | (c >> 12)));
            out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
        } else if (c <= 0x10FFFF) {
            out.push_back(static_cast<char>(0xF0 | (c >> 18)));
            out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3F)));
            out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
        } else {
            out.append("\xEF\xBF\xBD");
        }
    }
    return out;
}

bool is_python_space(char32_t c) {
    if (c < 0x80) return c == ' ' || (c >= 0x09 && c <= 0x0D) || (c >= 0x1C && c <= 0x1F);
    if (c > 0x10FFFF) return false;
    const auto ch = static_cast<UChar32>(c);
    if (u_charType(ch) == U_SPACE_SEPARATOR) return true;
    const auto bidi = u_charDirection(ch);
    return bidi == U_WHITE_SPACE_NEUTRAL || bidi == U_BLOCK_SEPARATOR || bidi == U_SEGMENT_SEPARATOR;
}

bool is_regex_space(char32_t c) {
    if (c < 0x80) return c == ' ' || (c >= 0x09 && c <= 0x0D);
    return c <= 0x10FFFF && u_hasBinaryProperty(static_cast<UChar32>(c), UCHAR_WHITE_SPACE);
}

bool is_python_word(char32_t c) {
    if (c < 0x80) return c == '_' || (c >= '0' && c <= '9') || ((c | 0x20) >= 'a' && (c | 0x20) <= 'z');
    if (c > 0x10FFFF) return false;
    const auto ch = static_cast<UChar32>(c);
    // str.isalnum(): isalpha (L*) or a numeric type (Decimal, Digit, Numeric).
    return u_isalpha(ch) || u_getIntPropertyValue(ch, UCHAR_NUMERIC_TYPE) != U_NT_NONE;
}

bool is_python_digit(char32_t c) {
    if (c < 0x80) return c >= '0' && c <= '9';
    return c <= 0x10FFFF && u_charType(static_cast<UChar32>(c)) == U_DECIMAL_DIGIT_NUMBER;
}

bool is_regex_letter(char32_t c) {
    if (c < 0x80) return (c | 0x20) >= 'a' && (c | 0x20) <= 'z';
    return c <= 0x10FFFF && (U_GET_GC_MASK(static_cast<UChar32>(c)) & U_GC_L_MASK) != 0;
}

bool is_regex_number(char32_t c) {
    if (c < 0x80) return c >= '0' && c <= '9';
    return c <= 0x10FFFF && (U_GET_GC_MASK(static_cast<UChar32>(c)) & U_GC_N_MASK) != 0;
}

std::u32string python_lower(std::u32string_view text) {
    bool ascii = true;
    for (char32_t c : text) ascii = ascii && c < 0x80;
    if (ascii) {
        std::u32string out(text);
        for (char32_t& c : out)
            if (c >= 'A' && c <= 'Z') c += 'a' - 'A';
        return out;
    }
    // ICU's root-locale full lower-casing applies the same SpecialCasing entries as CPython
    // (unconditional mappings and Final_Sigma; no language-specific rules).
    icu::UnicodeString s = to_icu(text);
    s.toLower(icu::Locale::getRoot());
    return from_icu(s);
}

std::u32string nfc(std::u32string_view text) {
    bool ascii = true;
    for (char32_t c : text) ascii = ascii && c < 0x80;
    if (ascii) return std::u32string(text);
    return normalize(text, &icu::Normalizer2::getNFCInstance);
}

std::u32string nfkc(std::u32string_view text) {
    return normalize(text, &icu::Normalizer2::getNFKCInstance);
}

std::u32string_view python_strip(std::u32string_view text) {
    std::size_t begin = 0, end = text.size();
    while (begin < end && is_python_space(text[begin])) ++begin;
    while (end > begin && is_python_space(text[end - 1])) --end;
    return text.substr(begin, end - begin);
}

}  // namespace phasefusion::text
