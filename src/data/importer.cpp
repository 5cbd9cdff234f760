#include "data/importer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "core/atomic_file.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "data/dataset_texts.h"
#include "data/feature_stats.h"
#include "data/label_captions.h"
#include "io/bvh_reader.h"
#include "io/label_tsv.h"
#include "io/motion_npy.h"
#include "io/npy.h"
#include "io/rig_map.h"
#include "motion/hml_features.h"
#include "motion/hml_recover.h"
#include "motion/resample.h"

namespace phasefusion::data {
namespace fs = std::filesystem;

namespace {

// What the label columns mean, found by their header names.
struct ColumnRoles {
    int description = -1, content = -1, style = -1, take = -1;
    std::vector<int> group;  // columns that make takes alike (everything but take and bookkeeping)
};

ColumnRoles find_roles(const io::LabelTable& t) {
    auto any_of = [&](std::initializer_list<const char*> names) {
        for (const char* n : names)
            if (int i = t.value_index(n); i >= 0) return i;
        return -1;
    };
    ColumnRoles r;
    r.description                                  = any_of({"description", "caption", "text", "label"});
    r.content                                      = any_of({"content", "motion", "action"});
    r.style                                        = any_of({"style"});
    r.take                                         = any_of({"take"});
    static const std::set<std::string> bookkeeping = {"frames",  "fps",  "duration",
                                                      "seconds", "take", "subject"};
    for (size_t i = 1; i < t.columns.size(); ++i) {
        std::string lower = t.columns[i];
        for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (!bookkeeping.count(lower)) r.group.push_back(static_cast<int>(i) - 1);
    }
    if (r.description < 0 && r.content < 0 && !r.group.empty()) r.description = r.group.front();
    return r;
}

std::string clip_stem(const std::string& relative) {
    std::string stem = fs::path(relative).stem().string();
    for (char& c : stem)
        if (c == ' ' || c == '#' || c == '/' || c == '\\') c = '_';
    return stem;
}

struct Window {
    std::string id;
    motion::JointPositions joints;   // recovered new_joints [T-1, 22, 3]
    motion::FeatureFrames features;  // [T-1, 263]
};

struct TakeResult {
    std::optional<std::string> skipped;  // why, when the take was not imported
    std::string rig;
    int source_frames = 0;
    double source_fps = 0;
    int n_frames      = 0;  // at the target fps
    std::vector<Window> windows;
};

TakeResult import_take(const fs::path& path, const std::string& stem, const ImportConfig& config) {
    TakeResult r;
    try {
        io::BVHFile bvh             = io::read_bvh(path);
        io::RigMap map              = io::select_rig_map(config.rig, bvh);
        r.rig                       = map.name;
        r.source_frames             = bvh.n_frames;
        r.source_fps                = bvh.fps();
        motion::JointPositions smpl = io::bvh_to_smpl(bvh, map);
        motion::JointPositions clip = motion::resample_linear(smpl, bvh.fps(), config.fps);
        r.n_frames                  = clip.n_frames;
        const int min_frames = std::max(2, static_cast<int>(std::lround(config.min_seconds * config.fps)));
        if (clip.n_frames < min_frames) {
            r.skipped = fmt::format("{} frames at {} fps, shorter than --min-seconds {}", clip.n_frames,
                                    config.fps, config.min_seconds);
            return r;
        }
        // Windows of at most max_frames joint frames, as even as possible, sharing no frames.
        const int max_frames =
            config.max_seconds > 0
                ? std::max(min_frames, static_cast<int>(std::lround(config.max_seconds * config.fps)))
                : clip.n_frames;
        const int n_windows = (clip.n_frames + max_frames - 1) / max_frames;
        const int length    = (clip.n_frames + n_windows - 1) / n_windows;
        for (int w = 0; w < n_windows; ++w) {
            int begin = w * length, end = std::min(clip.n_frames, begin + length);
            if (end - begin < min_frames) continue;
            motion::JointPositions part(end - begin, clip.n_joints);
            std::copy(clip.xyz.begin() + static_cast<long>(begin) * clip.n_joints * 3,
                      clip.xyz.begin() + static_cast<long>(end) * clip.n_joints * 3, part.xyz.begin());
            auto features = motion::extract_hml_features(part, motion::t2m_skeleton()).features;
            for (float v : features.values)
                PF_EXPECT_INPUT(std::isfinite(v), (Where{path.string(), 0, ""}),
                                "features are not finite (a zero-length bone in the mapped skeleton?); check "
                                "the rig map");
            Window win;
            win.id       = n_windows > 1 ? fmt::format("{}_{:02d}", stem, w) : stem;
            win.joints   = motion::recover_from_ric(features, motion::t2m_skeleton().n_joints());
            win.features = std::move(features);
            r.windows.push_back(std::move(win));
        }
    } catch (const Error& e) {
        if (e.kind() == ErrorKind::Internal) throw;
        r.skipped = e.what();
    }
    return r;
}

}  // namespace

void ImportConfig::validate() const {
    PF_EXPECT_INPUT(fs::is_directory(bvh_dir), (Where{bvh_dir.string(), 0, "--bvh"}), "not a folder");
    PF_EXPECT_INPUT(fs::is_regular_file(labels), (Where{labels.string(), 0, "--labels"}), "no such file");
    PF_EXPECT_INPUT(std::isfinite(fps) && fps >= 1 && fps <= 1000, (Where{"", 0, "--fps"}),
                    "{} is out of range [1, 1000]", fps);
    PF_EXPECT_INPUT(max_seconds >= 0 && min_seconds >= 0, (Where{"", 0, "--max-seconds"}), "must be >= 0");
    PF_EXPECT_INPUT(splits.val_fraction >= 0 && splits.test_fraction >= 0 &&
                        splits.val_fraction + splits.test_fraction < 1,
                    (Where{"", 0, "--val/--test"}), "fractions must be >= 0 and leave room for train");
}

ImportSummary import_bvh_dataset(const ImportConfig& config) {
    config.validate();
    const auto started   = std::chrono::steady_clock::now();
    io::LabelTable table = io::read_label_tsv(config.labels);
    ColumnRoles roles    = find_roles(table);
    // A map file with a mistake is the user's one input for every take: fail at once, not per file.
    if (config.rig != "auto") {
        const auto& names = io::builtin_rig_names();
        if (std::find(names.begin(), names.end(), config.rig) == names.end()) {
            if (fs::exists(config.rig))
                io::read_rig_map(config.rig);
            else
                io::builtin_rig_map(config.rig);  // throws, listing the built-in maps
        }
    }
    AtomicDirectory out(config.out, config.overwrite);
    for (const char* sub : {"new_joints", "new_joint_vecs", "texts"}) fs::create_directory(out.path() / sub);

    // Unique stems, in table order, so IDs do not depend on thread timing.
    const size_t n = table.rows.size();
    std::vector<std::string> stems(n);
    std::set<std::string> used;
    for (size_t i = 0; i < n; ++i) {
        std::string s = clip_stem(table.rows[i].path);
        for (int k = 2; used.count(s); ++k) s = clip_stem(table.rows[i].path) + "_" + std::to_string(k);
        used.insert(s);
        stems[i] = s;
    }

    std::vector<TakeResult> results(n);
    std::atomic<size_t> next{0};
    std::mutex progress_mutex;
    ProgressBar bar("importing", static_cast<int64_t>(n), "files", config.quiet);
    std::exception_ptr fault;
    auto work = [&]() {
        try {
            for (size_t i; (i = next++) < n;) {
                throw_if_cancelled();
                results[i] = import_take(config.bvh_dir / table.rows[i].path, stems[i], config);
                std::lock_guard lock(progress_mutex);
                bar.advance(1, table.rows[i].path);
            }
        } catch (...) {
            std::lock_guard lock(progress_mutex);
            if (!fault) fault = std::current_exception();
            next = n;
        }
    };
    int n_threads = config.threads > 0 ? config.threads : runtime_threads();
    std::vector<std::thread> pool;
    for (int k = 1; k < n_threads; ++k) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (fault) std::rethrow_exception(fault);
    throw_if_cancelled();
    bar.finish();

    ImportSummary summary;
    summary.n_rows = n;
    std::vector<TakeKey> keys;
    std::vector<size_t> imported;
    for (size_t i = 0; i < n; ++i) {
        const auto& row = table.rows[i];
        if (results[i].skipped) {
            summary.skipped.emplace_back(row.path, *results[i].skipped);
            continue;
        }
        if (results[i].windows.empty()) {
            summary.skipped.emplace_back(row.path, "no window long enough");
            continue;
        }
        std::string group;
        for (int c : roles.group) group += row.values[c] + '\t';
        std::string take = roles.take >= 0 ? row.values[roles.take] : "";
        keys.push_back({group, take + '\t' + row.path});
        imported.push_back(i);
    }
    if (config.strict && !summary.skipped.empty())
        PF_FAIL_INPUT((Where{summary.skipped.front().first, 0, ""}),
                      "--strict: {} file(s) could not be imported; first: {}", summary.skipped.size(),
                      summary.skipped.front().second);
    PF_EXPECT_INPUT(!imported.empty(), (Where{config.labels.string(), 0, ""}),
                    "no clip could be imported ({} skipped); first problem: {}", summary.skipped.size(),
                    summary.skipped.empty()
                        ? "none"
                        : summary.skipped.front().first + ": " + summary.skipped.front().second);
    std::vector<Split> splits = assign_splits(keys, config.splits);

    std::map<Split, std::vector<std::string>> split_ids;
    std::vector<const motion::FeatureFrames*> train_features, all_features;
    nlohmann::json clips = nlohmann::json::array();
    for (size_t k = 0; k < imported.size(); ++k) {
        size_t i            = imported[k];
        const auto& row     = table.rows[i];
        const TakeResult& r = results[i];
        ClipLabels labels;
        if (roles.description >= 0) labels.description = row.values[roles.description];
        if (roles.content >= 0) labels.content = row.values[roles.content];
        if (roles.style >= 0) labels.style = row.values[roles.style];
        if (roles.content >= 0) labels.description.clear();  // content/style make better sentences
        std::string texts = format_texts(captions_for_labels(labels));
        ++summary.n_takes;
        ++summary.rigs[r.rig];
        summary.n_joint_frames += r.n_frames;
        for (const auto& w : r.windows) {
            io::write_joints_npy(out.path() / "new_joints" / (w.id + ".npy"), w.joints);
            io::write_features_npy(out.path() / "new_joint_vecs" / (w.id + ".npy"), w.features);
            write_file_atomic(out.path() / "texts" / (w.id + ".txt"), texts);
            split_ids[splits[k]].push_back(w.id);
            (splits[k] == Split::Train ? train_features : all_features).push_back(&w.features);
            summary.n_feature_frames += w.features.n_frames;
            ++summary.n_clips;
            ++summary.split_clips[split_name(splits[k])];
            clips.push_back({{"id", w.id},
                             {"source", row.path},
                             {"rig", r.rig},
                             {"split", split_name(splits[k])},
                             {"source_fps", r.source_fps},
                             {"source_frames", r.source_frames},
                             {"feature_frames", w.features.n_frames}});
        }
    }
    summary.seconds_of_motion = static_cast<double>(summary.n_joint_frames) / config.fps;

    // Mean/Std over the train split, as HumanML3D computes them; all clips when train is empty.
    if (train_features.empty()) {
        log::warn("import", "the train split is empty; Mean/Std come from all clips");
        train_features = all_features;
    }
    motion::HmlLayout layout(motion::t2m_skeleton().n_joints());
    FeatureStats stats        = compute_feature_stats(train_features, layout);
    summary.n_zero_std_groups = stats.n_zero_groups;
    io::write_npy_f32(out.path() / "Mean.npy", {stats.mean.size()}, std::span<const float>(stats.mean));
    io::write_npy_f32(out.path() / "Std.npy", {stats.std.size()}, std::span<const float>(stats.std));

    auto write_list = [&](const std::string& name, std::initializer_list<Split> which) {
        std::string text;
        for (Split s : which)
            for (const auto& id : split_ids[s]) text += id + "\n";
        write_file_atomic(out.path() / (name + ".txt"), text);
    };
    write_list("train", {Split::Train});
    write_list("val", {Split::Val});
    write_list("test", {Split::Test});
    write_list("train_val", {Split::Train, Split::Val});
    write_list("all", {Split::Train, Split::Val, Split::Test});

    std::string licence;
    for (fs::path dir = config.bvh_dir; !dir.empty(); dir = dir.parent_path()) {
        if (fs::exists(dir / "LICENSE")) {
            std::string text = read_file(dir / "LICENSE");
            licence          = text.substr(0, text.find('\n'));
            break;
        }
        if (dir == dir.parent_path()) break;
    }
    nlohmann::json skipped = nlohmann::json::array();
    for (const auto& [file, why] : summary.skipped) skipped.push_back({{"file", file}, {"why", why}});
    nlohmann::json meta = {
        {"format", "phasefusion-dataset"},
        {"format_version", 1},
        {"source", fs::absolute(config.bvh_dir).lexically_normal().string()},
        {"labels", fs::absolute(config.labels).lexically_normal().string()},
        {"licence", licence.empty() ? "unknown (no LICENSE file beside the BVH folder)" : licence},
        {"fps", config.fps},
        {"skeleton", "t2m"},
        {"feature_dim", layout.dim},
        {"import_options",
         {{"rig", config.rig},
          {"fps", config.fps},
          {"max_seconds", config.max_seconds},
          {"min_seconds", config.min_seconds},
          {"val_fraction", config.splits.val_fraction},
          {"test_fraction", config.splits.test_fraction}}},
        {"stats",
         {{"split", train_features.size() == all_features.size() ? "all" : "train"},
          {"zero_std_groups_set_to_1", stats.n_zero_groups}}},
        {"clips", clips},
        {"skipped", skipped},
    };
    write_file_atomic(out.path() / "meta.json", meta.dump(1) + "\n");
    throw_if_cancelled();
    out.commit();
    summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return summary;
}

}  // namespace phasefusion::data
