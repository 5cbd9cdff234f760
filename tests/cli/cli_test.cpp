// CLI tests: run build/phasefusion and check exit codes, the usage texts, the one-line error
// format (DESIGN.md "Conventions": `phasefusion: error: FILE:LINE: ...`, exit 2 for bad input)
// and that a failed command leaves no partial output. This file: help/flags, features, recover
// and export; cli_import_test.cpp: import and info on datasets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <regex>
#include <tuple>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/npy.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;

const std::string kGolden = "golden/hml3d/";

// True when the usage text has `flag` as a whole option name ("--in" but not "--info").
bool names_flag(const std::string& text, const std::string& flag) {
    return std::regex_search(text, std::regex("(^|[\\s,])" + flag + "([\\s,=]|$)"));
}

// ---------------------------------------------------------------------------------------------
// Help, version, flags

struct HelpCase {
    std::string command;
    std::vector<std::string> names;  // contract flags (or positionals) the usage must show
};

TEST(CliHelp, EverySubcommandAnswersHelpWithItsContractFlags) {
    const std::vector<HelpCase> cases = {
        {"features", {"--in", "--out", "--skeleton"}},
        {"recover", {"--in", "--out", "--skeleton"}},
        {"import", {"--bvh", "--labels", "--out", "--rig", "--fps"}},
        {"info", {"path", "--json"}},
        {"export", {"--in", "--out"}},
    };
    for (const auto& c : cases) {
        RunResult r = run({c.command, "--help"});
        ASSERT_EQ(r.exit_code, 0) << r.describe();
        EXPECT_NE(r.out.find("Usage: phasefusion " + c.command), std::string::npos)
            << c.command << " --help has no usage line: " << r.describe();
        for (const auto& flag : c.names)
            EXPECT_TRUE(names_flag(r.out, flag)) << c.command << " --help does not name " << flag << ":\n"
                                                 << r.out;
    }
}

TEST(CliHelp, TopLevelHelpListsEverySubcommand) {
    RunResult r = run({"--help"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    for (const char* sub : {"import", "info", "export", "features", "recover"})
        EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string("\\n\\s+") + sub + "\\s")))
            << "phasefusion --help does not list '" << sub << "':\n"
            << r.out;
}

TEST(CliHelp, VersionExitsZero) {
    RunResult r = run({"--version"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.out.rfind("phasefusion ", 0), 0u) << r.describe();
    EXPECT_GT(r.out.size(), std::strlen("phasefusion \n")) << "empty version string: " << r.describe();
}

TEST(CliFlags, UnknownFlagExits2AndNamesIt) {
    const std::vector<std::vector<std::string>> commands = {
        {"features", "--in", "a.npy", "--out", "b.npy"},
        {"recover", "--in", "a.npy", "--out", "b.npy"},
        {"import", "--bvh", "a", "--labels", "b.tsv", "--out", "c"},
        {"info", "a.npy"},
        {"export", "--in", "a.npy", "--out", "b.bvh"},
    };
    for (auto args : commands) {
        args.push_back("--no-such-flag");
        RunResult r = run(args);
        EXPECT_EQ(r.exit_code, 2) << r.describe();
        EXPECT_NE(r.err.find("--no-such-flag"), std::string::npos)
            << "stderr does not name the flag: " << r.describe();
    }
    RunResult top = run({"--no-such-flag"});
    EXPECT_EQ(top.exit_code, 2) << top.describe();
    RunResult sub = run({"no-such-command"});
    EXPECT_EQ(sub.exit_code, 2) << sub.describe();
    RunResult none = run({});
    EXPECT_EQ(none.exit_code, 2) << none.describe();
}

TEST(CliFlags, MissingRequiredFlagExits2AndNamesIt) {
    struct Case {
        std::vector<std::string> args;
        std::string missing;
    };
    const std::vector<Case> cases = {
        {{"features", "--in", "a.npy"}, "--out"},
        {{"features", "--out", "a.npy"}, "--in"},
        {{"recover", "--in", "a.npy"}, "--out"},
        {{"import", "--bvh", "a", "--out", "c"}, "--labels"},
        {{"import", "--labels", "a.tsv", "--out", "c"}, "--bvh"},
        {{"import", "--bvh", "a", "--labels", "b.tsv"}, "--out"},
        {{"info"}, "path"},
        {{"export", "--out", "b.bvh"}, "--in"},
    };
    for (const auto& c : cases) {
        RunResult r = run(c.args);
        EXPECT_EQ(r.exit_code, 2) << r.describe();
        EXPECT_NE(r.err.find(c.missing), std::string::npos)
            << "stderr does not name " << c.missing << ": " << r.describe();
    }
}

TEST(CliFlags, OutOfRangeValueExits2) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"import", "--bvh", "a", "--labels", "b.tsv", "--out", "c", "--fps", "0"},
          std::vector<std::string>{"export", "--in", "a.npy", "--out", "b.bvh", "--units", "km"}}) {
        RunResult r = run(args);
        EXPECT_EQ(r.exit_code, 2) << r.describe();
    }
}

// ---------------------------------------------------------------------------------------------
// features / recover / export: broken inputs

// Input files go to in/, outputs to out/ (which must stay empty after every failure).
class CliBrokenNpy : public ::testing::Test {
  protected:
    void SetUp() override {
        fs::create_directory(tmp_ / "in");
        fs::create_directory(tmp_ / "out");
        auto path = shared_path(kGolden + "real000021_joints.npy");
        ASSERT_TRUE(fs::exists(path));
        joints_ = io::read_npy(path);  // [180, 22, 3] float32
        ASSERT_EQ(joints_.shape, (std::vector<size_t>{180, 22, 3}));
    }
    fs::path in(const std::string& name) const { return tmp_ / "in" / name; }
    fs::path out_dir() const { return tmp_ / "out"; }

    // The first `n_frames` frames of the golden joints as raw float32 bytes.
    std::string joint_bytes(size_t n_frames) const {
        std::string bytes(n_frames * 66 * 4, '\0');
        for (size_t i = 0; i < n_frames * 66; ++i) {
            float v = static_cast<float>(joints_.values[i]);
            std::memcpy(bytes.data() + 4 * i, &v, 4);
        }
        return bytes;
    }

    // Runs `command --in input --out out/x.npy ...` and checks exit 2, the error line and that
    // nothing was written.
    void expect_rejected(const std::string& command, const fs::path& input,
                         const std::vector<std::string>& needles, const std::vector<std::string>& extra = {},
                         const std::string& out_name = "x.npy") {
        std::vector<std::string> args = {command, "--in", input.string(), "--out",
                                         (out_dir() / out_name).string()};
        args.insert(args.end(), extra.begin(), extra.end());
        RunResult r = run(args);
        EXPECT_TRUE(is_input_error(r, needles));
        EXPECT_TRUE(wrote_nothing(out_dir() / out_name, out_dir()));
    }

    TempDir tmp_;
    io::NpyArray joints_;
};

TEST_F(CliBrokenNpy, FeaturesRejectsFortranOrder) {
    auto p = in("fortran.npy");
    write_bytes(p,
                npy_bytes("'descr': '<f4', 'fortran_order': True, 'shape': (20, 22, 3), ", joint_bytes(20)));
    expect_rejected("features", p, {p.string(), "fortran_order"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsInt16) {
    auto p = in("int16.npy");
    write_bytes(p, npy_bytes("'descr': '<i2', 'fortran_order': False, 'shape': (20, 22, 3), ",
                             std::string(20 * 66 * 2, '\1')));
    expect_rejected("features", p, {p.string(), "descr", "<i2"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsUint8) {
    auto p = in("uint8.npy");
    write_bytes(p, npy_bytes("'descr': '|u1', 'fortran_order': False, 'shape': (20, 22, 3), ",
                             std::string(20 * 66, '\1')));
    expect_rejected("features", p, {p.string(), "descr", "|u1"});
}

// int64/int32 parse as npy, but joint positions must be float: no silent conversion.
TEST_F(CliBrokenNpy, FeaturesRejectsIntegerJoints) {
    for (const auto& [descr, dtype, item] : {std::tuple{"<i8", "int64", 8}, std::tuple{"<i4", "int32", 4}}) {
        SCOPED_TRACE(dtype);
        auto p = in(std::string(dtype) + ".npy");
        write_bytes(p, npy_bytes(std::string("'descr': '") + descr +
                                     "', 'fortran_order': False, 'shape': (20, 22, 3), ",
                                 std::string(20 * 66 * static_cast<size_t>(item), '\0')));
        expect_rejected("features", p,
                        {p.string(), "descr",
                         std::string("dtype ") + dtype + ": joint positions must be float32 or float64"});
    }
}

TEST_F(CliBrokenNpy, FeaturesRejectsTwoDimensions) {
    auto p = in("flat.npy");
    write_bytes(p, npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 66), ", joint_bytes(20)));
    expect_rejected("features", p, {p.string(), "shape", "[20, 66]"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsTruncatedData) {
    auto p = in("truncated.npy");
    std::string whole =
        npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 22, 3), ", joint_bytes(20));
    write_bytes(p, whole.substr(0, whole.size() - 20 * 66 * 2));  // half the data is missing
    expect_rejected("features", p, {p.string(), "data"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsAFileThatIsNotNpy) {
    auto p = in("text.npy");
    write_bytes(p, "frame,x,y,z\n0,0.1,0.9,0.2\n1,0.1,0.9,0.3\n");
    expect_rejected("features", p, {p.string(), "magic"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsNaN) {
    auto p = in("nan.npy");
    std::vector<double> v(joints_.values.begin(), joints_.values.begin() + 20 * 66);
    v[7 * 66 + 5] = std::nan("");  // frame 7, joint 1, axis z
    io::write_npy_f32(p, {20, 22, 3}, std::span<const double>(v));
    expect_rejected("features", p, {p.string(), "data"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsASingleFrame) {
    auto p = in("one_frame.npy");
    write_bytes(p,
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (1, 22, 3), ", joint_bytes(1)));
    expect_rejected("features", p, {p.string(), "shape"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsWrongJointCountForKit) {
    auto p = in("t2m_joints.npy");  // 22 joints; kit has 21
    write_bytes(p,
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 22, 3), ", joint_bytes(20)));
    expect_rejected("features", p, {p.string(), "shape", "21"}, {"--skeleton", "kit"});
}

TEST_F(CliBrokenNpy, FeaturesRejectsUnknownSkeleton) {
    auto p = in("good.npy");
    write_bytes(p,
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 22, 3), ", joint_bytes(20)));
    expect_rejected("features", p, {"--skeleton", "smplx"}, {"--skeleton", "smplx"});
}

TEST_F(CliBrokenNpy, FeaturesFailureKeepsAnExistingOutput) {
    // A failed run must not replace or damage what is already at --out.
    auto p = in("nan.npy");
    std::vector<double> v(joints_.values.begin(), joints_.values.begin() + 20 * 66);
    v[100] = INFINITY;
    io::write_npy_f32(p, {20, 22, 3}, std::span<const double>(v));
    auto old = out_dir() / "x.npy";
    write_bytes(old, "previous result");
    RunResult r = run({"features", "--in", p.string(), "--out", old.string()});
    EXPECT_TRUE(is_input_error(r, {p.string(), "data"}));
    EXPECT_EQ(read_file(old), "previous result");
    EXPECT_EQ(count_entries(out_dir()), 1u) << listing(out_dir());
}

TEST_F(CliBrokenNpy, RecoverRejectsWrongColumnCount) {
    auto p = in("feats250.npy");
    std::vector<float> v(30 * 250, 0.25f);
    io::write_npy_f32(p, {30, 250}, std::span<const float>(v));
    expect_rejected("recover", p, {p.string(), "shape", "263", "250"});
    // 250 is not kit's 251 either.
    expect_rejected("recover", p, {p.string(), "shape", "251"}, {"--skeleton", "kit"});
}

TEST_F(CliBrokenNpy, RecoverRejectsNaN) {
    auto p = in("feats_nan.npy");
    std::vector<float> v(30 * 263, 0.0f);
    v[12 * 263 + 100] = std::nanf("");
    io::write_npy_f32(p, {30, 263}, std::span<const float>(v));
    expect_rejected("recover", p, {p.string(), "data"});
}

TEST_F(CliBrokenNpy, ExportRejectsAnNpyThatIsNeitherFeaturesNorJoints) {
    auto p = in("odd.npy");
    std::vector<float> v(30 * 7, 0.5f);
    io::write_npy_f32(p, {30, 7}, std::span<const float>(v));
    expect_rejected("export", p, {p.string(), "shape"}, {}, "x.bvh");

    auto q = in("odd3.npy");  // [T, 22, 4]: three dimensions, but not xyz
    std::vector<float> w(10 * 22 * 4, 0.5f);
    io::write_npy_f32(q, {10, 22, 4}, std::span<const float>(w));
    expect_rejected("export", q, {q.string(), "shape"}, {}, "x.bvh");
}

// Non-finite values in an npy the command wrote, or -1 when it cannot be read (for messages).
long count_nonfinite(const fs::path& path) {
    if (!fs::exists(path)) return 0;
    try {
        auto a = io::read_npy(path);
        return static_cast<long>(
            std::count_if(a.values.begin(), a.values.end(), [](double v) { return !std::isfinite(v); }));
    } catch (const std::exception&) {
        return -1;
    }
}

TEST_F(CliBrokenNpy, FeaturesRejectsACollapsedSkeleton) {
    // Finite input, but every joint at one point: all bones have zero length, so no features
    // exist. `import` reports this case ("features are not finite"); `features` must too, never
    // exit 0 with NaN in its output.
    auto p = in("collapsed.npy");
    std::vector<float> v(20 * 66, 0.5f);
    io::write_npy_f32(p, {20, 22, 3}, std::span<const float>(v));
    auto out    = out_dir() / "x.npy";
    RunResult r = run({"features", "--in", p.string(), "--out", out.string()});
    EXPECT_TRUE(is_input_error(r, {p.string()})) << "FAIL (bug in the binary): features on zero-length bones "
                                                    "must exit 2 naming the input; the output has "
                                                 << count_nonfinite(out) << " non-finite values";
    EXPECT_TRUE(wrote_nothing(out, out_dir()));
}

TEST_F(CliBrokenNpy, FeaturesRejectsZeroTargetOffsets) {
    auto joints = in("good.npy");
    write_bytes(joints,
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 22, 3), ", joint_bytes(20)));
    auto offsets = in("zero_offsets.npy");
    std::vector<float> zeros(22 * 3, 0.0f);
    io::write_npy_f32(offsets, {22, 3}, std::span<const float>(zeros));
    auto out    = out_dir() / "x.npy";
    RunResult r = run(
        {"features", "--in", joints.string(), "--out", out.string(), "--target-offsets", offsets.string()});
    EXPECT_TRUE(is_input_error(r, {offsets.string()}))
        << "FAIL (bug in the binary): all-zero --target-offsets must exit 2 naming that file; the output has "
        << count_nonfinite(out) << " non-finite values";
    EXPECT_TRUE(wrote_nothing(out, out_dir()));
}

TEST_F(CliBrokenNpy, ExportRejectsACollapsedSkeleton) {
    // The same input through export: the BVH must not get NaN offsets that `info` then rejects.
    auto p = in("collapsed.npy");
    std::vector<float> v(20 * 66, 0.5f);
    io::write_npy_f32(p, {20, 22, 3}, std::span<const float>(v));
    auto out    = out_dir() / "x.bvh";
    RunResult r = run({"export", "--in", p.string(), "--out", out.string()});
    std::string readback;
    if (fs::exists(out)) readback = run({"info", out.string()}).err;
    EXPECT_TRUE(is_input_error(r, {p.string()})) << "FAIL (bug in the binary): export of zero-length bones "
                                                    "must exit 2 naming the input; `info` on what it "
                                                    "wrote says: "
                                                 << readback;
    EXPECT_TRUE(wrote_nothing(out, out_dir()));
}

TEST_F(CliBrokenNpy, MissingOutputFolderExits2NamingIt) {
    auto p = in("good.npy");
    write_bytes(p,
                npy_bytes("'descr': '<f4', 'fortran_order': False, 'shape': (20, 22, 3), ", joint_bytes(20)));
    auto missing = tmp_ / "no_such_folder";
    for (const auto& [command, name] :
         {std::pair<std::string, std::string>{"features", "x.npy"}, {"export", "x.bvh"}}) {
        RunResult r = run({command, "--in", p.string(), "--out", (missing / name).string()});
        EXPECT_TRUE(is_input_error(r, {(missing / name).string()})) << command;
        EXPECT_FALSE(fs::exists(missing)) << command;
    }
}

TEST_F(CliBrokenNpy, InfoRejectsWhatItCannotDescribe) {
    auto text = in("notes.txt");
    write_bytes(text, "not motion\n");
    auto bad_npy = in("bad.npy");
    write_bytes(bad_npy, "abc");
    auto bad_bvh = in("bad.bvh");
    write_bytes(bad_bvh, "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n}\n");  // line 4: two values, not three
    auto not_dataset                                          = tmp_ / "in";
    const std::vector<std::pair<fs::path, std::string>> cases = {{tmp_ / "no_such_file.npy", ""},
                                                                 {text, ""},
                                                                 {bad_npy, ": magic"},
                                                                 {bad_bvh, ":4"},
                                                                 {not_dataset, ""}};
    for (const auto& [path, detail] : cases) {
        RunResult r = run({"info", path.string(), "--json"});
        EXPECT_TRUE(is_input_error(r, {path.string() + detail}));
        EXPECT_TRUE(r.out.empty()) << "stdout must stay empty on failure: " << r.describe();
    }
}

// ---------------------------------------------------------------------------------------------
// features / recover / export: happy paths against ../shared/golden

// Runs a command that must succeed, leaving exactly its output in `dir`.
RunResult run_ok(const std::vector<std::string>& args) {
    RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(error_lines(r).empty()) << r.describe();
    return r;
}

// Column-wise check: |got - want| <= tol(column) everywhere; reports the first mismatch by frame
// and column, and requires the contact columns (the last 4) to be equal.
void expect_features_match(const io::NpyArray& got, const io::NpyArray& want,
                           const std::vector<double>& tol) {
    ASSERT_EQ(got.shape, want.shape);
    const size_t d = want.shape[1];
    size_t n_bad   = 0;
    for (size_t i = 0; i < want.values.size(); ++i) {
        size_t f = i / d, c = i % d;
        double g = got.values[i], w = want.values[i];
        bool ok = c >= d - 4 ? g == w : std::abs(g - w) <= tol[c];
        if (!ok && n_bad++ < 5)
            ADD_FAILURE() << (c >= d - 4 ? "foot contact" : "feature") << " column " << c << ", frame " << f
                          << ": " << g << " vs " << w << " (tolerance " << (c >= d - 4 ? 0.0 : tol[c]) << ")";
    }
    EXPECT_EQ(n_bad, 0u) << "mismatching values";
}

TEST(CliFeatures, T2mMatchesGolden) {
    TempDir tmp;
    auto in  = shared_path(kGolden + "real000021_joints.npy");
    auto out = tmp / "feats.npy";
    run_ok({"features", "--in", in.string(), "--out", out.string()});
    ASSERT_TRUE(fs::exists(out));
    EXPECT_EQ(count_entries(tmp.path()), 1u) << listing(tmp.path());
    io::NpyArray got = io::read_npy(out);
    EXPECT_EQ(got.dtype, io::NpyDType::Float32);
    ASSERT_EQ(got.shape, (std::vector<size_t>{179, 263}));
    io::NpyArray want = io::read_npy(shared_path(kGolden + "real000021_feats.npy"));
    expect_features_match(got, want, std::vector<double>(263, 1e-4));
}

TEST(CliFeatures, KitMatchesGolden) {
    TempDir tmp;
    auto in  = shared_path(kGolden + "kit_real000021_mapped_12p5fps_yaw40_joints.npy");
    auto out = tmp / "feats.npy";
    run_ok({"features", "--in", in.string(), "--out", out.string(), "--skeleton", "kit"});
    io::NpyArray got = io::read_npy(out);
    EXPECT_EQ(got.dtype, io::NpyDType::Float32);
    ASSERT_EQ(got.shape.size(), 2u);
    ASSERT_EQ(got.shape[1], 251u);
    io::NpyArray want = io::read_npy(shared_path(kGolden + "kit_real000021_mapped_12p5fps_yaw40_feats.npy"));
    // KIT is in millimetres: the tolerance scales with each column's magnitude.
    std::vector<double> tol(251, 1e-4);
    for (size_t i = 0; i < want.values.size(); ++i)
        tol[i % 251] = std::max(tol[i % 251], 1e-4 * std::abs(want.values[i]));
    expect_features_match(got, want, tol);
}

TEST(CliRecover, OfficialSampleMatches) {
    TempDir tmp;
    auto in  = shared_path(kGolden + "official_012314_new_joint_vecs.npy");
    auto out = tmp / "joints.npy";
    run_ok({"recover", "--in", in.string(), "--out", out.string()});
    EXPECT_EQ(count_entries(tmp.path()), 1u) << listing(tmp.path());
    io::NpyArray got  = io::read_npy(out);
    io::NpyArray want = io::read_npy(shared_path(kGolden + "official_012314_new_joints.npy"));
    EXPECT_EQ(got.dtype, io::NpyDType::Float32);
    ASSERT_EQ(got.shape, want.shape);
    double max_abs = 0;
    size_t where   = 0;
    for (size_t i = 0; i < want.values.size(); ++i) {
        double d = std::abs(got.values[i] - want.values[i]);
        if (!(d <= max_abs)) max_abs = std::isnan(d) ? INFINITY : d, where = i;
    }
    EXPECT_LE(max_abs, 1e-6) << "frame " << where / 66 << ", joint " << (where / 3) % 22 << ", axis "
                             << "xyz"[where % 3] << ": " << got.values[where] << " vs " << want.values[where];
}

}  // namespace
}  // namespace phasefusion::test
