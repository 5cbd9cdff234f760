// The strict config reader and the resume helpers that train-pae and train-diffusion share.
#include "core/config_json.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/training_resume.h"
#include "support/temp_dir.h"

namespace phasefusion {
namespace {

struct Config {
    bool flag   = false;
    int count   = 3;
    double rate = 0.5;
    std::string name;
};

template <class Fn>
void visit(Config& c, Fn&& fn) {
    fn("flag", c.flag);
    fn("count", c.count);
    fn("rate", c.rate);
    fn("name", c.name);
}

Config read(const std::string& text) {
    Config c;
    read_config_fields(
        parse_config_object(text, "c.json"), c, [](auto& config, auto&& fn) { visit(config, fn); }, {"kind"},
        "c.json");
    return c;
}

// The message of the BadInput that reading `text` throws.
std::string error_of(const std::string& text) {
    try {
        read(text);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        return e.what();
    }
    return "(no error)";
}

TEST(ConfigJson, ReadsEachFieldWithItsTypeAndKeepsDefaults) {
    Config c = read(R"({"flag": true, "rate": 2, "name": "x", "kind": "whatever"})");
    EXPECT_TRUE(c.flag);
    EXPECT_EQ(c.count, 3);
    EXPECT_EQ(c.rate, 2.0);
    EXPECT_EQ(c.name, "x");
    EXPECT_EQ(read(R"({"count": -2147483648})").count, -2147483648);
    EXPECT_EQ(read(R"({"count": 2147483647})").count, 2147483647);
}

TEST(ConfigJson, RefusesWrongTypesOutOfRangeIntegersAndUnknownKeys) {
    for (const char* bad : {R"({"count": 1e10})", R"({"count": 2.5})", R"({"count": 2147483648})",
                            R"({"count": -2147483649})", R"({"count": 18446744073709551615})",
                            R"({"count": true})", R"({"flag": 1})", R"({"rate": "1"})", R"({"name": 3})"}) {
        SCOPED_TRACE(bad);
        EXPECT_NE(error_of(bad).find("wrong type or out of range"), std::string::npos) << error_of(bad);
    }
    EXPECT_NE(error_of(R"({"cuont": 3})").find("cuont"), std::string::npos);
    EXPECT_NE(error_of(R"({"rate": 1e999})").find("not valid JSON"), std::string::npos);
    EXPECT_NE(error_of("[1]").find("expected a JSON object"), std::string::npos);
}

TEST(ConfigJson, UnsignedFieldsRefuseNegatives) {
    // A seed is uint64_t: -1 must not wrap to 2^64 - 1, while the full unsigned range is accepted.
    EXPECT_TRUE(json_fits<uint64_t>(nlohmann::json::parse("18446744073709551615")));
    EXPECT_TRUE(json_fits<uint64_t>(nlohmann::json::parse("0")));
    EXPECT_FALSE(json_fits<uint64_t>(nlohmann::json::parse("-1")));
    EXPECT_FALSE(json_fits<unsigned>(nlohmann::json::parse("-1")));
    EXPECT_FALSE(json_fits<unsigned>(nlohmann::json::parse("4294967296")));
    EXPECT_TRUE(json_fits<int>(nlohmann::json::parse("-1")));
}

TEST(TrainingResume, FieldsThatOnlyChangeHowLongARunGoesMayDiffer) {
    nlohmann::json a = {{"steps", 10}, {"threads", 1}, {"time_budget_s", 0}};
    nlohmann::json b = {{"steps", 10}, {"threads", 2}, {"time_budget_s", 60}};
    EXPECT_TRUE(same_training(a, b));
    b["steps"] = 11;
    EXPECT_FALSE(same_training(a, b));
}

TEST(TrainingResume, RemovesOnlyTheTemporariesOfItsOwnFiles) {
    test::TempDir dir;
    for (const char* f :
         {".checkpoint.pfb.tmp-1a2b", ".pae.pfb.tmp-x", "checkpoint.pfb", ".other.tmp-1", "notes"})
        write_file_atomic(dir / f, "x");
    remove_stale_temporaries(dir.path(), {"checkpoint.pfb", "pae.pfb"});
    EXPECT_FALSE(std::filesystem::exists(dir / ".checkpoint.pfb.tmp-1a2b"));
    EXPECT_FALSE(std::filesystem::exists(dir / ".pae.pfb.tmp-x"));
    for (const char* kept : {"checkpoint.pfb", ".other.tmp-1", "notes"})
        EXPECT_TRUE(std::filesystem::exists(dir / kept)) << kept;
}

TEST(TrainingResume, CosineDecayRunsFromMaxToMin) {
    EXPECT_DOUBLE_EQ(cosine_decay(1e-3, 1e-5, 0, 100), 1e-3);
    EXPECT_DOUBLE_EQ(cosine_decay(1e-3, 1e-5, 50, 100), 0.5 * (1e-3 + 1e-5));
    EXPECT_DOUBLE_EQ(cosine_decay(1e-3, 1e-5, 100, 100), 1e-5);
    EXPECT_DOUBLE_EQ(cosine_decay(1e-3, 1e-5, 150, 100), 1e-5);
}

}  // namespace
}  // namespace phasefusion
