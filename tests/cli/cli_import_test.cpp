// CLI tests of `phasefusion import` (BVH folder + labels TSV -> dataset folder), `info` on the
// result and `export` of an imported clip, on real Bandai files from ../shared/data. Broken BVH
// files are made by editing a real one; every failure must exit 2, name the BVH file and line and
// leave no output folder (nor a temporary one beside it).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/npy.h"
#include "io/rig_map.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {
namespace fs = std::filesystem;

const std::string kBandai                 = "data/bandai/dataset-2";
const std::string kHeader                 = "path\tcontent\tstyle\ttake\n";
const std::vector<std::string> kGoodFiles = {
    "dataset-2_raise-up-both-hands_active_008.bvh",
    "dataset-2_raise-up-both-hands_active_022.bvh",
    "dataset-2_raise-up-both-hands_active_037.bvh",
};

std::vector<std::string> read_lines(const fs::path& path) {
    std::vector<std::string> lines;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    return lines;
}

// A labels row for data/NAME.
std::string label_row(const std::string& name, const std::string& take) {
    return "data/" + name + "\traise-up-both-hands\tactive\t" + take + "\n";
}

// A broken BVH: its file name and the 1-based line the error must point at (0: any line).
struct BrokenBvh {
    std::string name;
    long line = 0;
};

// tmp/bvh/data holds copies of real files and broken variants; outputs go to tmp/out/, which
// must stay empty after every failure.
class CliImport : public ::testing::Test {
  protected:
    void SetUp() override {
        fs::create_directories(tmp_ / "bvh" / "data");
        fs::create_directory(tmp_ / "out");
        for (const auto& name : kGoodFiles) {
            auto src = shared_path(kBandai + "/data/" + name);
            ASSERT_TRUE(fs::exists(src));
            fs::copy_file(src, tmp_ / "bvh" / "data" / name);
        }
        source_ = read_file(tmp_ / "bvh" / "data" / kGoodFiles[0]);
        ASSERT_NE(source_.find("\nMOTION"), std::string::npos);
    }

    fs::path bvh_dir() const { return tmp_ / "bvh"; }
    fs::path out_dir() const { return tmp_ / "out"; }
    fs::path out() const { return tmp_ / "out" / "ds"; }

    fs::path write_labels(const std::string& body, const std::string& name = "labels.tsv") const {
        fs::path p = tmp_ / name;
        write_bytes(p, body);
        return p;
    }

    // Byte offset of the start of motion line `k` (0-based) of the source file.
    size_t motion_line(int k) const {
        size_t pos = source_.find("Frame Time:");
        pos        = source_.find('\n', pos) + 1;
        for (int i = 0; i < k; ++i) pos = source_.find('\n', pos) + 1;
        return pos;
    }

    BrokenBvh write_bvh(const std::string& name, const std::string& text, long line) const {
        write_bytes(bvh_dir() / "data" / name, text);
        return {name, line};
    }

    // Cut in the middle of the 21st of 42 motion lines.
    BrokenBvh truncated() const {
        size_t cut = motion_line(20) + 300;
        return write_bvh("broken_truncated.bvh", source_.substr(0, cut), 0);
    }
    // Hips declares 6 channels but names only 5.
    BrokenBvh channel_names() const {
        std::string t = source_;
        size_t pos    = t.find("CHANNELS 6", t.find("JOINT Hips"));
        size_t end    = t.find('\n', pos);
        t.replace(pos, end - pos, "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation");
        return write_bvh("broken_channels.bvh", t, line_of(t, pos));
    }
    // Motion line 10 lacks its last value.
    BrokenBvh short_motion_line() const {
        std::string t = source_;
        size_t begin = motion_line(10), end = t.find('\n', begin);
        std::string line = t.substr(begin, end - begin);
        while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
        line = line.substr(0, line.find_last_of(" \t"));
        t.replace(begin, end - begin, line);
        return write_bvh("broken_short_line.bvh", t, line_of(t, begin));
    }
    // The 8th value of motion line 5 is nan.
    BrokenBvh nan_value() const {
        std::string t = source_;
        size_t begin = motion_line(5), pos = begin;
        for (int i = 0; i < 7; ++i) pos = t.find(' ', pos) + 1;
        t.replace(pos, t.find(' ', pos) - pos, "nan");
        return write_bvh("broken_nan.bvh", t, line_of(t, begin));
    }
    // The hierarchy alone.
    BrokenBvh no_motion() const {
        return write_bvh("broken_no_motion.bvh", source_.substr(0, source_.find("\nMOTION") + 1), 0);
    }
    // Every joint renamed: no built-in rig map fits.
    BrokenBvh unknown_joints() const {
        std::string t = std::regex_replace(source_, std::regex("(ROOT|JOINT) (\\w+)"), "$1 Xq_$2");
        return write_bvh("broken_joint_names.bvh", t, 0);
    }

    std::vector<std::string> import_args(const fs::path& labels,
                                         const std::vector<std::string>& extra = {}) const {
        std::vector<std::string> a = {"import",        "--bvh", bvh_dir().string(), "--labels",
                                      labels.string(), "--out", out().string(),     "--no-progress",
                                      "--threads",     "2"};
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    }

    TempDir tmp_;
    std::string source_;  // kGoodFiles[0]
};

// ---------------------------------------------------------------------------------------------
// Broken BVH files, one at a time, with --strict (beside a good file).

enum class Broken { Truncated, ChannelNames, ShortMotionLine, NaN, NoMotion, UnknownJoints };

class CliImportBrokenBvh : public CliImport, public ::testing::WithParamInterface<Broken> {
  protected:
    BrokenBvh make(Broken b) const {
        switch (b) {
            case Broken::Truncated:
                return truncated();
            case Broken::ChannelNames:
                return channel_names();
            case Broken::ShortMotionLine:
                return short_motion_line();
            case Broken::NaN:
                return nan_value();
            case Broken::NoMotion:
                return no_motion();
            case Broken::UnknownJoints:
                return unknown_joints();
        }
        return {};
    }
};

TEST_P(CliImportBrokenBvh, StrictFailsNamingFileAndLineAndWritesNothing) {
    BrokenBvh b    = make(GetParam());
    auto labels    = write_labels(kHeader + label_row(kGoodFiles[0], "001") + label_row(b.name, "002"));
    RunResult r    = run(import_args(labels, {"--strict"}));
    std::string at = b.line > 0 ? b.name + ":" + std::to_string(b.line) : b.name + ":";
    EXPECT_TRUE(is_input_error(r, {at}));
    if (b.line == 0) {
        auto lines = error_lines(r);
        if (!lines.empty()) {
            std::regex name_line(std::regex_replace(b.name, std::regex("\\."), "\\.") + ":[1-9][0-9]*");
            EXPECT_TRUE(std::regex_search(lines[0], name_line))
                << "the error names " << b.name << " but no line: " << lines[0];
        }
    }
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

TEST_P(CliImportBrokenBvh, NonStrictSkipsTheBrokenFileAndSaysWhy) {
    BrokenBvh b = make(GetParam());
    auto labels = write_labels(kHeader + label_row(kGoodFiles[0], "001") + label_row(b.name, "002"));
    RunResult r = run(import_args(labels));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(error_lines(r).empty()) << r.describe();
    EXPECT_EQ(read_lines(out() / "all.txt"),
              (std::vector<std::string>{fs::path(kGoodFiles[0]).stem().string()}));
    // One stderr line says which file was skipped, and why, with the line.
    std::istringstream in(r.err);
    std::string skipped;
    for (std::string line; std::getline(in, line);)
        if (line.find("skipped") != std::string::npos && line.find(b.name) != std::string::npos)
            skipped = line;
    ASSERT_FALSE(skipped.empty()) << "stderr does not report " << b.name << " as skipped: " << r.describe();
    if (b.line > 0) {
        EXPECT_NE(skipped.find(b.name + ":" + std::to_string(b.line)), std::string::npos) << skipped;
    }
    EXPECT_GT(skipped.size(), skipped.find(b.name) + b.name.size() + 4) << "no reason given: " << skipped;
    // meta.json lists it too.
    auto meta = nlohmann::json::parse(read_file(out() / "meta.json"));
    EXPECT_NE(meta["skipped"].dump().find(b.name), std::string::npos) << meta["skipped"].dump();
    EXPECT_EQ(count_entries(out_dir()), 1u) << listing(out_dir());
}

std::string broken_name(const ::testing::TestParamInfo<Broken>& info) {
    static const char* const kNames[] = {"Truncated", "ChannelNames", "ShortMotionLine",
                                         "NaN",       "NoMotion",     "UnknownJoints"};
    return kNames[static_cast<int>(info.param)];
}

void PrintTo(Broken b, std::ostream* os) {
    *os << broken_name(::testing::TestParamInfo<Broken>(b, 0));
}

INSTANTIATE_TEST_SUITE_P(Each, CliImportBrokenBvh,
                         ::testing::Values(Broken::Truncated, Broken::ChannelNames, Broken::ShortMotionLine,
                                           Broken::NaN, Broken::NoMotion, Broken::UnknownJoints),
                         broken_name);

TEST_F(CliImport, EveryFileBrokenExits2WithoutStrict) {
    std::string body = kHeader;
    int take         = 1;
    for (const BrokenBvh& b :
         {truncated(), channel_names(), short_motion_line(), nan_value(), no_motion(), unknown_joints()})
        body += label_row(b.name, std::to_string(take++));
    auto labels = write_labels(body);
    RunResult r = run(import_args(labels));
    EXPECT_TRUE(is_input_error(r, {labels.string(), "broken_"}));
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

// ---------------------------------------------------------------------------------------------
// Bad flags and labels

// The rig names that `import --help` lists for --rig ("Rig map: auto, bandai, ..., or a map file").
std::vector<std::string> rigs_in_help() {
    RunResult r = run({"import", "--help"});
    std::smatch m;
    std::vector<std::string> names;
    if (!std::regex_search(r.out, m, std::regex("Rig map: ([a-z_0-9, ]+), or a map file"))) {
        ADD_FAILURE() << "import --help does not list the rigs as 'Rig map: A, B, ..., or a map file':\n"
                      << r.out;
        return names;
    }
    std::string list = m[1];
    std::regex word("[a-z_0-9]+");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), word); it != std::sregex_iterator(); ++it)
        if (it->str() != "auto") names.push_back(it->str());
    return names;
}

TEST_F(CliImport, UnknownRigExits2AndListsTheBuiltInRigs) {
    auto labels                      = write_labels(kHeader + label_row(kGoodFiles[0], "001"));
    RunResult r                      = run(import_args(labels, {"--rig", "no_such_rig"}));
    std::vector<std::string> needles = {"--rig", "no_such_rig"};
    const auto& rigs                 = io::builtin_rig_names();
    ASSERT_GE(rigs.size(), 4u);
    needles.insert(needles.end(), rigs.begin(), rigs.end());
    EXPECT_TRUE(is_input_error(r, needles));
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

TEST_F(CliImport, EveryRigNamedInHelpIsAccepted) {
    // `import --help` is the user's list of --rig values. A built-in rig that does not fit the
    // file is an error about its joints naming the BVH file, never "unknown rig".
    auto labels = write_labels(kHeader + label_row(kGoodFiles[0], "001"));
    auto rigs   = rigs_in_help();
    EXPECT_GE(rigs.size(), 4u);
    for (const auto& rig : rigs) {
        RunResult r = run(import_args(labels, {"--rig", rig}));
        if (r.err.find("unknown") != std::string::npos) {
            ADD_FAILURE() << "FAIL (bug in the binary): `import --help` offers --rig " << rig
                          << " but import rejects it as unknown: " << r.describe();
        } else if (rig == "bandai") {
            EXPECT_EQ(r.exit_code, 0) << r.describe();
        } else if (r.exit_code != 0) {
            EXPECT_TRUE(is_input_error(r, {kGoodFiles[0]})) << "rig " << rig;
            EXPECT_TRUE(wrote_nothing(out(), out_dir())) << "rig " << rig;
        }
        std::error_code ec;
        fs::remove_all(out(), ec);
    }
}

TEST_F(CliImport, LabelsRowWithWrongColumnCountNamesFileAndLine) {
    auto labels = write_labels(kHeader + label_row(kGoodFiles[0], "001") + "data/" + kGoodFiles[1] +
                               "\tactive\t002\n" + label_row(kGoodFiles[2], "003"));
    RunResult r = run(import_args(labels));
    EXPECT_TRUE(is_input_error(r, {labels.string() + ":3"}));
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

TEST_F(CliImport, MissingBvhFolderExits2) {
    auto labels  = write_labels(kHeader + label_row(kGoodFiles[0], "001"));
    auto missing = tmp_ / "no_such_folder";
    auto args    = import_args(labels);
    args[2]      = missing.string();
    RunResult r  = run(args);
    EXPECT_TRUE(is_input_error(r, {missing.string(), "--bvh"}));
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

TEST_F(CliImport, MissingLabelsFileExits2) {
    auto missing = tmp_ / "no_such_labels.tsv";
    RunResult r  = run(import_args(missing));
    EXPECT_TRUE(is_input_error(r, {missing.string(), "--labels"}));
    EXPECT_TRUE(wrote_nothing(out(), out_dir()));
}

TEST_F(CliImport, ExistingOutputFolderWithoutForceIsLeftAlone) {
    fs::create_directory(out());
    write_bytes(out() / "mine.txt", "keep me");
    auto labels = write_labels(kHeader + label_row(kGoodFiles[0], "001"));
    RunResult r = run(import_args(labels));
    EXPECT_TRUE(is_input_error(r, {out().string(), "--force"}));
    EXPECT_EQ(count_entries(out()), 1u) << listing(out());
    EXPECT_EQ(read_file(out() / "mine.txt"), "keep me");
    EXPECT_EQ(count_entries(out_dir()), 1u) << listing(out_dir());
}

TEST_F(CliImport, ForceReplacesAnExistingOutputFolder) {
    fs::create_directory(out());
    write_bytes(out() / "mine.txt", "old");
    auto labels = write_labels(kHeader + label_row(kGoodFiles[0], "001"));
    RunResult r = run(import_args(labels, {"--force"}));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_FALSE(fs::exists(out() / "mine.txt"));
    EXPECT_TRUE(fs::is_regular_file(out() / "all.txt"));
    EXPECT_EQ(count_entries(out_dir()), 1u)
        << "the old tree or a temporary is left beside the output:" << listing(out_dir());
}

TEST_F(CliImport, InterruptedImportExits130AndLeavesNothing) {
    // SIGINT while the import works (DESIGN.md: "SIGINT is 130 after cleanup"; importer.h: "a
    // failed or interrupted import leaves nothing"). All 490 real files on one thread take over a
    // second; the signal goes as soon as the temporary output folder appears.
    auto bandai = shared_path(kBandai);
    auto index  = read_lines(bandai / "index.tsv");
    ASSERT_GT(index.size(), 100u);
    std::string body = kHeader;
    for (size_t i = 1; i < index.size(); ++i) {  // path, content, style, take (not frames)
        size_t end = 0;
        for (int k = 0; k < 4; ++k) end = index[i].find('\t', end) + 1;
        body += index[i].substr(0, end - 1) + "\n";
    }
    auto labels        = write_labels(body);
    Child child        = start({"import", "--bvh", bandai.string(), "--labels", labels.string(), "--out",
                                out().string(), "--no-progress", "--threads", "1"});
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    bool working       = false;
    auto exited        = [&] {  // without reaping it: finish() collects the status
        siginfo_t info{};
        return ::waitid(P_PID, static_cast<id_t>(child.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 &&
               info.si_pid != 0;
    };
    while (!working && std::chrono::steady_clock::now() < give_up && !exited()) {
        working = count_entries(out_dir()) > 0;
        if (!working) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::kill(child.pid, SIGINT);
    RunResult r = finish(child);
    if (r.exit_code == 0) GTEST_SKIP() << "inconclusive: the import finished before SIGINT arrived";
    EXPECT_TRUE(working) << "no temporary output folder appeared: " << r.describe();
    EXPECT_EQ(r.exit_code, 130) << "FAIL (bug in the binary): SIGINT must clean up and exit 130: "
                                << r.describe();
    EXPECT_TRUE(wrote_nothing(out(), out_dir()))
        << "FAIL (bug in the binary): an interrupted import left its temporary folder behind";
}

// ---------------------------------------------------------------------------------------------
// Happy path: 3 real files -> dataset -> info -> export -> info

class CliImportReal : public ::testing::Test {
  protected:
    void SetUp() override {
        bandai_ = shared_path(kBandai);
        ASSERT_TRUE(fs::is_directory(bandai_));
        std::string body = kHeader;
        for (size_t i = 0; i < kGoodFiles.size(); ++i) body += label_row(kGoodFiles[i], fmt_take(i));
        labels_ = tmp_ / "labels.tsv";
        write_bytes(labels_, body);
        fs::create_directory(tmp_ / "out");
        out_        = tmp_ / "out" / "ds";
        RunResult r = run({"import", "--bvh", bandai_.string(), "--labels", labels_.string(), "--out",
                           out_.string(), "--no-progress"});
        ASSERT_EQ(r.exit_code, 0) << r.describe();
        ASSERT_TRUE(error_lines(r).empty()) << r.describe();
        ids_ = read_lines(out_ / "all.txt");
    }
    static std::string fmt_take(size_t i) { return "00" + std::to_string(i + 1); }

    TempDir tmp_;
    fs::path bandai_, labels_, out_;
    std::vector<std::string> ids_;
};

TEST_F(CliImportReal, WritesTheHumanML3DLayout) {
    EXPECT_EQ(count_entries(tmp_ / "out"), 1u)
        << "a temporary left beside the dataset:" << listing(tmp_ / "out");
    for (const char* f : {"new_joints", "new_joint_vecs", "texts"})
        EXPECT_TRUE(fs::is_directory(out_ / f)) << f;
    for (const char* f : {"train.txt", "val.txt", "test.txt", "all.txt", "Mean.npy", "Std.npy", "meta.json"})
        EXPECT_TRUE(fs::is_regular_file(out_ / f)) << f;
    ASSERT_EQ(ids_.size(), kGoodFiles.size());

    // The splits partition all.txt.
    std::multiset<std::string> in_splits;
    for (const char* f : {"train.txt", "val.txt", "test.txt"})
        for (const auto& id : read_lines(out_ / f)) in_splits.insert(id);
    EXPECT_EQ(in_splits, std::multiset<std::string>(ids_.begin(), ids_.end()));

    for (const auto& id : ids_) {
        auto feats = io::read_npy(out_ / "new_joint_vecs" / (id + ".npy"));
        ASSERT_EQ(feats.shape.size(), 2u) << id;
        EXPECT_EQ(feats.shape[1], 263u) << id;
        auto joints = io::read_npy(out_ / "new_joints" / (id + ".npy"));
        ASSERT_EQ(joints.shape.size(), 3u) << id;
        EXPECT_EQ(joints.shape[1], 22u) << id;
        EXPECT_EQ(joints.shape[2], 3u) << id;
        EXPECT_FALSE(read_file(out_ / "texts" / (id + ".txt")).empty()) << id;
    }
    for (const char* f : {"Mean.npy", "Std.npy"}) {
        auto a = io::read_npy(out_ / f);
        EXPECT_EQ(a.shape, (std::vector<size_t>{263})) << f;
    }
    auto std_ = io::read_npy(out_ / "Std.npy");
    for (size_t i = 0; i < std_.values.size(); ++i) EXPECT_GT(std_.values[i], 0) << "Std column " << i;
}

TEST_F(CliImportReal, InfoCountsTheClipsOfAllTxt) {
    RunResult r = run({"info", out_.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "stdout is not one JSON object: " << r.out;
    EXPECT_EQ(j["kind"], "dataset");
    EXPECT_EQ(j["clips"].get<size_t>(), ids_.size()) << r.out;
    EXPECT_EQ(j["feature_dim"], 263) << r.out;
    EXPECT_EQ(j["joints"], 22) << r.out;
    EXPECT_EQ(j["mean_std"], true) << r.out;
}

TEST_F(CliImportReal, ExportedClipReadsBackAsBvh) {
    ASSERT_FALSE(ids_.empty());
    auto joints_npy = out_ / "new_joints" / (ids_[0] + ".npy");
    auto n_frames   = io::read_npy(joints_npy).shape.at(0);
    auto bvh_dir    = tmp_ / "bvh_out";
    fs::create_directory(bvh_dir);
    auto bvh    = bvh_dir / "clip.bvh";
    RunResult e = run({"export", "--in", joints_npy.string(), "--out", bvh.string()});
    ASSERT_EQ(e.exit_code, 0) << e.describe();
    EXPECT_EQ(count_entries(bvh_dir), 1u) << listing(bvh_dir);

    RunResult r = run({"info", bvh.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j["kind"], "bvh");
    EXPECT_EQ(j["joints"], 22) << r.out;
    EXPECT_EQ(j["frames"].get<size_t>(), n_frames) << r.out;
    EXPECT_DOUBLE_EQ(j["fps"].get<double>(), 20.0) << r.out;

    // The features of the same clip export to the same frame count.
    auto feats_npy = out_ / "new_joint_vecs" / (ids_[0] + ".npy");
    auto bvh2      = bvh_dir / "clip_from_features.bvh";
    RunResult e2   = run({"export", "--in", feats_npy.string(), "--out", bvh2.string()});
    ASSERT_EQ(e2.exit_code, 0) << e2.describe();
    RunResult r2 = run({"info", bvh2.string(), "--json"});
    ASSERT_EQ(r2.exit_code, 0) << r2.describe();
    auto j2 = nlohmann::json::parse(r2.out, nullptr, false);
    ASSERT_FALSE(j2.is_discarded()) << r2.out;
    EXPECT_EQ(j2["joints"], 22);
    EXPECT_EQ(j2["frames"].get<size_t>(), io::read_npy(feats_npy).shape.at(0));
}

}  // namespace
}  // namespace phasefusion::test
