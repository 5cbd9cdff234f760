#include "core/strict_json.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace phasefusion {
namespace {

// The field and message of the error parsing `text` raises ("" and "" when none).
std::pair<std::string, std::string> refusal(const std::string& text, int depth = 4) {
    try {
        (void)parse_strict_json(text, "f.json", depth, "hint");
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        return {e.where().field, e.message()};
    }
    return {"", ""};
}

TEST(StrictJson, KeepsWhatPlainJsonKeeps) {
    const auto j = parse_strict_json(R"({"a": [1, {"b": 2}], "c": "x"})", "f.json", 4, "hint");
    EXPECT_EQ(j, nlohmann::json::parse(R"({"a": [1, {"b": 2}], "c": "x"})"));
    // The same key in two objects is not a repeat.
    EXPECT_NO_THROW(parse_strict_json(R"([{"k": 1}, {"k": 2}])", "f.json", 4, "hint"));
}

TEST(StrictJson, RefusesARepeatedKeyNamingItsPath) {
    EXPECT_EQ(refusal(R"({"a": 1, "a": 2})").first, "a");
    const auto [field, message] = refusal(R"({"s": [{"t": 1}, {"t": 1, "t": 2}]})");
    EXPECT_EQ(field, "s[1].t");
    EXPECT_NE(message.find("repeated key"), std::string::npos) << message;
}

TEST(StrictJson, RefusesNestingPastTheLimitNamingWhere) {
    EXPECT_EQ(refusal("[[[[]]]]", 4).first, "");  // four levels: allowed
    const auto [field, message] = refusal(R"({"a": [[[[]]]]})", 4);
    EXPECT_EQ(field, "a[0][0][0]");
    EXPECT_NE(message.find("nested deeper than 4 levels; hint"), std::string::npos) << message;
    // Deep enough to overflow a recursive writer: refused, not a crash.
    const std::string deep = std::string(200000, '[') + std::string(200000, ']');
    EXPECT_NE(refusal(deep, 8).second.find("nested deeper than 8"), std::string::npos);
}

TEST(StrictJson, TextThatIsNotJsonHasNoField) {
    for (const char* bad : {"", "{", "[1,]", R"({"a": 1e999})", "{} {}"}) {
        const auto [field, message] = refusal(bad);
        EXPECT_EQ(field, "") << bad;
        EXPECT_NE(message.find("not valid JSON"), std::string::npos) << bad << ": " << message;
    }
}

}  // namespace
}  // namespace phasefusion
