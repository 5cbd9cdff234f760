// The per-caption feature cache: hits and misses, the file round trip, and that features of
// another encoder identity are never served.
#include "text/text_feature_cache.h"

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "support/temp_dir.h"

namespace phasefusion::text {
namespace {

using FileState = TextFeatureCache::FileState;

TEST(TextFeatureCache, CountsHitsAndMisses) {
    TextFeatureCache cache("encoder A", 3);
    EXPECT_FALSE(cache.find("a person walks").has_value());
    cache.insert("a person walks", std::vector<float>{1, 2, 3});
    const auto f = cache.find("a person walks");
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(*f, (std::vector<float>{1, 2, 3}));
    EXPECT_FALSE(cache.find("a person runs").has_value());
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(cache.misses(), 2u);
    EXPECT_EQ(cache.size(), 1u);
    EXPECT_TRUE(cache.dirty());
}

TEST(TextFeatureCache, FileRoundTripServesTheSameFeatures) {
    test::TempDir tmp;
    const auto file = tmp / "clip.features.pfb";
    {
        TextFeatureCache cache("encoder A", 2, file);
        EXPECT_EQ(cache.file_state(), FileState::Absent);
        cache.insert("walk", std::vector<float>{0.5f, -1.25f});
        cache.insert("jump \xe2\x80\x9chigh\xe2\x80\x9d\n", std::vector<float>{3.0f, 1e-30f});
        cache.save(file);
        EXPECT_FALSE(cache.dirty());
    }
    const std::string first = read_file(file);
    TextFeatureCache again("encoder A", 2, file);
    EXPECT_EQ(again.file_state(), FileState::Loaded);
    EXPECT_EQ(again.size(), 2u);
    EXPECT_EQ(*again.find("walk"), (std::vector<float>{0.5f, -1.25f}));
    EXPECT_EQ(*again.find("jump \xe2\x80\x9chigh\xe2\x80\x9d\n"), (std::vector<float>{3.0f, 1e-30f}));
    again.save(file);
    EXPECT_EQ(read_file(file), first) << "the same content writes the same bytes";
}

TEST(TextFeatureCache, AnotherEncoderIdentityIsStale) {
    test::TempDir tmp;
    const auto file = tmp / "clip.features.pfb";
    {
        TextFeatureCache cache("encoder A", 2);
        cache.insert("walk", std::vector<float>{1, 2});
        cache.save(file);
    }
    TextFeatureCache other("encoder B", 2, file);
    EXPECT_EQ(other.file_state(), FileState::Stale);
    EXPECT_EQ(other.size(), 0u);
    EXPECT_FALSE(other.find("walk").has_value());
    TextFeatureCache wider("encoder A", 3, file);
    EXPECT_EQ(wider.file_state(), FileState::Stale);
    EXPECT_FALSE(wider.find("walk").has_value());

    // Saving under the new identity replaces the stale file.
    other.insert("walk", std::vector<float>{7, 8});
    other.save(file);
    TextFeatureCache reread("encoder B", 2, file);
    EXPECT_EQ(reread.file_state(), FileState::Loaded);
    EXPECT_EQ(*reread.find("walk"), (std::vector<float>{7, 8}));
    EXPECT_EQ(TextFeatureCache("encoder A", 2, file).file_state(), FileState::Stale);
}

TEST(TextFeatureCache, UnreadableFileIsIgnoredNotFatal) {
    test::TempDir tmp;
    const auto file = tmp / "clip.features.pfb";
    {
        TextFeatureCache cache("encoder A", 2);
        cache.insert("walk", std::vector<float>{1, 2});
        cache.save(file);
    }
    std::string bytes = read_file(file);
    bytes[bytes.size() - 1] ^= 0x40;  // a feature byte: the checksum no longer matches
    write_file_atomic(file, bytes);
    TextFeatureCache cache("encoder A", 2, file);
    EXPECT_EQ(cache.file_state(), FileState::Unreadable);
    EXPECT_EQ(cache.size(), 0u);
    write_file_atomic(file, "junk");
    EXPECT_EQ(TextFeatureCache("encoder A", 2, file).file_state(), FileState::Unreadable);
}

TEST(TextFeatureCache, WrongFeatureSizeIsAnInternalError) {
    TextFeatureCache cache("encoder A", 2);
    EXPECT_THROW(cache.insert("walk", std::vector<float>{1, 2, 3}), std::exception);
}

}  // namespace
}  // namespace phasefusion::text
