#include "core/error.h"

#include <gtest/gtest.h>

namespace phasefusion {
namespace {

TEST(Error, WhatNamesFileLineFieldAndContext) {
    Error e(ErrorKind::BadInput, Where{"clip.bvh", 12, "CHANNELS"}, "expected 6 names, found 5");
    EXPECT_STREQ(e.what(), "clip.bvh:12: CHANNELS: expected 6 names, found 5");
    e.add_context("importing data");
    EXPECT_STREQ(e.what(), "clip.bvh:12: CHANNELS: expected 6 names, found 5 (while importing data)");
}

TEST(Error, ExpectInputThrowsBadInputWithFormattedMessage) {
    try {
        PF_EXPECT_INPUT(1 + 1 == 3, (Where{"f.npy", 0, "shape"}), "expected {} dims, got {}", 3, 2);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_STREQ(e.what(), "f.npy: shape: expected 3 dims, got 2");
    }
}

TEST(Error, CheckThrowsInternalWithSourceLocation) {
    try {
        PF_CHECK(false, "value {}", 7);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Internal);
        EXPECT_EQ(e.where().file, "error_test.cpp");
        EXPECT_GT(e.where().line, 0);
        EXPECT_NE(e.message().find("value 7"), std::string::npos);
    }
}

}  // namespace
}  // namespace phasefusion
