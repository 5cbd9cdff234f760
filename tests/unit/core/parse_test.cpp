#include "core/parse.h"

#include <gtest/gtest.h>

#include <cmath>

namespace phasefusion {
namespace {

TEST(Parse, IntegersAreStrictAndRanged) {
    Where w{"", 0, "--steps"};
    EXPECT_EQ(parse_int("42", w, 0, 100), 42);
    EXPECT_EQ(parse_int("-3", w, -5, 5), -3);
    EXPECT_THROW(parse_int("42x", w, 0, 100), Error);
    EXPECT_THROW(parse_int("", w, 0, 100), Error);
    EXPECT_THROW(parse_int("101", w, 0, 100), Error);
    try {
        parse_int("7.5", w, 0, 10);
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--steps"), std::string::npos);
    }
}

TEST(Parse, DoublesRejectGarbageAndNonFinite) {
    Where w{"", 0, "--fps"};
    EXPECT_DOUBLE_EQ(parse_double("12.5", w, 0, 100), 12.5);
    EXPECT_DOUBLE_EQ(parse_double("+1e1", w, 0, 100), 10.0);
    EXPECT_THROW(parse_double("nan", w, 0, 100), Error);
    EXPECT_THROW(parse_double("1,5", w, 0, 100), Error);
    double v = 0;
    EXPECT_TRUE(try_parse_double("nan", v));
    EXPECT_TRUE(std::isnan(v));
    EXPECT_FALSE(try_parse_double("0x", v));
}

}  // namespace
}  // namespace phasefusion
