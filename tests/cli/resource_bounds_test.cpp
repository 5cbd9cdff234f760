// Resource bounds (issue 6): inputs far past the configured maxima end in one clear error line
// (exit 2, FILE:LINE, the limit named) with bounded peak memory, never an allocation sized by the
// input's claims, a stack overflow or a hang. The inputs are generated on the fly, streamed to a
// temporary file.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

namespace fs = std::filesystem;

// Peak resident memory the child may reach on these inputs, in kB. They are 12 to 70 MB on disk
// and read_bvh holds the text whole, so the bound is the file plus a fixed margin: what it rules
// out is memory that grows with the joint or frame counts the file claims. The sanitizers' shadow
// memory and quarantine raise the margin.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kMarginKB = 1024 * 1024;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr long kMarginKB = 1024 * 1024;
#else
constexpr long kMarginKB = 256 * 1024;
#endif
#else
constexpr long kMarginKB = 256 * 1024;
#endif

// Writes a file through a 1 MB buffer: `emit` is called with the stream until it returns false.
void stream_to(const fs::path& path, const std::function<void(std::ofstream&)>& emit) {
    std::ofstream out(path, std::ios::binary);
    static char buffer[1 << 20];
    out.rdbuf()->pubsetbuf(buffer, sizeof buffer);
    emit(out);
    out.flush();
    ASSERT_TRUE(out.good()) << "cannot write " << path;
}

long file_kb(const fs::path& path) {
    return static_cast<long>(fs::file_size(path) / 1024);
}

constexpr long kMillion = 1'000'000;

class ResourceBounds : public ::testing::Test {
  protected:
    TempDir dir_;
};

TEST_F(ResourceBounds, BvhWithAMillionSiblingJointsStopsAtTheJointLimit) {
    // ROOT with 10^6 children, flat (the depth limit is not what stops it): about 60 MB.
    fs::path bvh = dir_ / "million_joints.bvh";
    stream_to(bvh, [](std::ofstream& out) {
        out << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
               "Xrotation Yrotation\n";
        for (long j = 0; j < kMillion; ++j)
            out << "JOINT j" << j << "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n";
        out << "}\nMOTION\nFrames: 1\nFrame Time: 0.05\n0 0 0 0 0 0\n";
    });
    RunResult r = run({"info", bvh.string(), "--json"}, 120);
    // The 10,000th joint (BVHLimits::max_joints, End Sites included) opens on line 6 + 5 * 9,999.
    EXPECT_TRUE(
        is_input_error(r, {bvh.string() + ":" + std::to_string(6 + 5 * 9999), "more than 10000 joints"}));
    EXPECT_TRUE(r.out.empty()) << r.describe();
    // read_bvh keeps the text and the joints it accepted (at most BVHLimits::max_joints), never
    // anything per joint it only declares.
    EXPECT_LT(r.max_rss_kb, file_kb(bvh) + kMarginKB) << r.describe();
}

TEST_F(ResourceBounds, BvhNestedAMillionDeepStopsAtTheDepthLimit) {
    // Each joint inside the previous one: a recursive parser without a bound overflows its stack.
    fs::path bvh = dir_ / "million_deep.bvh";
    stream_to(bvh, [](std::ofstream& out) {
        out << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
        for (long j = 0; j < kMillion; ++j) out << "JOINT j" << j << "\n{\nOFFSET 0 1 0\n";
        for (long j = 0; j <= kMillion; ++j) out << "}\n";
        out << "MOTION\nFrames: 1\nFrame Time: 0.05\n0 0 0\n";
    });
    RunResult r = run({"info", bvh.string(), "--json"}, 120);
    EXPECT_TRUE(is_input_error(r, {bvh.string() + ":", "nested more than 256 deep"}));
    EXPECT_EQ(r.signal, 0) << r.describe();
    EXPECT_LT(r.max_rss_kb, file_kb(bvh) + kMarginKB) << r.describe();
}

// A two-joint skeleton: ROOT with 6 channels and one 3-channel child, 9 values a frame.
void two_joint_hierarchy(std::ofstream& out) {
    out << "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
           "Xrotation Yrotation\nJOINT Spine\n{\nOFFSET 0 10 0\nCHANNELS 3 Zrotation Xrotation "
           "Yrotation\nEnd Site\n{\nOFFSET 0 10 0\n}\n}\n}\n";
}
constexpr long kFramesLine = 17;  // the "Frames:" line after two_joint_hierarchy's 15 lines + MOTION

TEST_F(ResourceBounds, BvhClaimingFramesPastTheValueLimitFailsBeforeReadingThem) {
    // 1.2 million frames of 9 channels claimed (10.8 M values, over BVHLimits::max_values = 10 M),
    // three present: refused at the Frames line, before anything is allocated for them.
    fs::path bvh = dir_ / "too_many_frames.bvh";
    stream_to(bvh, [](std::ofstream& out) {
        two_joint_hierarchy(out);
        out << "MOTION\nFrames: 1200000\nFrame Time: 0.05\n";
        for (int f = 0; f < 3; ++f) out << "0 0 0 0 0 0 0 0 0\n";
    });
    RunResult r = run({"info", bvh.string(), "--json"});
    EXPECT_TRUE(is_input_error(
        r, {bvh.string() + ":" + std::to_string(kFramesLine), "1200000 frames", "10000000 values"}));
    EXPECT_LT(r.max_rss_kb, kMarginKB) << r.describe();

    // An absurd count cannot overflow the check.
    stream_to(bvh, [](std::ofstream& out) {
        two_joint_hierarchy(out);
        out << "MOTION\nFrames: 99999999999999999\nFrame Time: 0.05\n0 0 0 0 0 0 0 0 0\n";
    });
    r = run({"info", bvh.string(), "--json"});
    EXPECT_TRUE(is_input_error(r, {bvh.string() + ":" + std::to_string(kFramesLine)}));
    EXPECT_LT(r.max_rss_kb, kMarginKB) << r.describe();
}

TEST_F(ResourceBounds, BvhWithAMillionFramesUnderTheLimitIsReadInBoundedMemory) {
    // 1,000,001 real frames of 9 channels (9 M values, under the limit): accepted, and the memory
    // stays within the text plus a margin (about 18 MB of text, 36 MB of floats).
    fs::path bvh = dir_ / "million_frames.bvh";
    stream_to(bvh, [](std::ofstream& out) {
        two_joint_hierarchy(out);
        out << "MOTION\nFrames: " << kMillion + 1 << "\nFrame Time: 0.05\n";
        for (long f = 0; f <= kMillion; ++f) out << "0 " << (f % 100) << " 0 0 0 0 0 1 0\n";
    });
    RunResult r = run({"info", bvh.string(), "--json"}, 120);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["frames"].get<long>(), kMillion + 1);
    EXPECT_EQ(j["channels"].get<int>(), 9);
    EXPECT_LT(r.max_rss_kb, file_kb(bvh) + kMarginKB) << r.describe();

    // One row short of the count it claims: a clear truncation error, not a read past the end.
    stream_to(bvh, [](std::ofstream& out) {
        two_joint_hierarchy(out);
        out << "MOTION\nFrames: " << kMillion + 1 << "\nFrame Time: 0.05\n";
        for (long f = 0; f < kMillion; ++f) out << "0 0 0 0 0 0 0 0 0\n";
    });
    r = run({"info", bvh.string(), "--json"}, 120);
    EXPECT_TRUE(is_input_error(r, {bvh.string() + ":"}));
    EXPECT_LT(r.max_rss_kb, file_kb(bvh) + kMarginKB) << r.describe();
}

TEST_F(ResourceBounds, BvhOfAHundredMillionBlankLinesIsReadInMemoryNearItsSize) {
    // 10^8 blank lines between two frames (100 MB): an index of the lines would cost 16 bytes each,
    // 1.6 GB; the reader walks them instead and keeps only the text.
    fs::path bvh = dir_ / "blank_lines.bvh";
    stream_to(bvh, [](std::ofstream& out) {
        two_joint_hierarchy(out);
        out << "MOTION\nFrames: 2\nFrame Time: 0.05\n0 0 0 0 0 0 0 0 0\n";
        const std::string blanks(1 << 20, '\n');
        for (int k = 0; k < 100 * kMillion / (1 << 20); ++k) out << blanks;
        out << "1 2 3 4 5 6 7 8 9\n";
    });
    RunResult r = run({"info", bvh.string(), "--json"}, 120);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(nlohmann::json::parse(r.out)["frames"].get<long>(), 2);
    EXPECT_LT(r.max_rss_kb, file_kb(bvh) + kMarginKB) << r.describe();
}

}  // namespace
}  // namespace phasefusion::test
