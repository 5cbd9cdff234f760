// Import of real Bandai Namco and CMU takes from ../shared/data, and the round trip
// dataset joints -> BVH -> joints.
#include "data/importer.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "data/dataset_dir.h"
#include "io/bvh_reader.h"
#include "io/bvh_writer.h"
#include "io/joints_to_bvh.h"
#include "io/rig_map.h"
#include "motion/hml_skeleton.h"
#include "support/shared_data.h"
#include "support/temp_dir.h"

namespace phasefusion::data {
namespace {

namespace fs = std::filesystem;

const char* kBandai = "data/bandai/dataset-2";

// Seven takes of one cell and one of another: enough for every split.
fs::path write_bandai_labels(const test::TempDir& dir) {
    std::string tsv = "path\tcontent\tstyle\ttake\n", walks, run;
    auto idx        = read_file(test::shared_path(std::string(kBandai) + "/index.tsv"));
    int n_walk      = 0;
    for (size_t pos = idx.find('\n') + 1; pos < idx.size();) {
        size_t end       = idx.find('\n', pos);
        std::string line = idx.substr(pos, end - pos);
        pos              = end + 1;
        std::string row  = line.substr(0, line.rfind('\t')) + "\n";  // drop the frames column
        if (line.find("\twalk\tnormal\t") != std::string::npos && n_walk < 7) walks += row, ++n_walk;
        if (line.find("\trun\t") != std::string::npos && run.empty()) run = row;
    }
    EXPECT_EQ(n_walk, 7);
    write_file_atomic(dir / "labels.tsv", tsv + walks + run);
    return dir / "labels.tsv";
}

TEST(Importer, BandaiTakesBecomeAHumanML3DFolder) {
    test::TempDir dir;
    ImportConfig c;
    c.bvh_dir = test::shared_path(kBandai);
    c.labels  = write_bandai_labels(dir);
    c.out     = dir / "ds";
    c.quiet   = true;
    auto s    = import_bvh_dataset(c);
    EXPECT_EQ(s.n_takes, 8u);
    EXPECT_TRUE(s.skipped.empty());
    EXPECT_EQ(s.rigs["bandai"], 8u);

    DatasetDir ds(c.out);
    auto all = ds.split_ids("all");
    EXPECT_EQ(all.size(), s.n_clips);
    EXPECT_EQ(ds.split_ids("train").size() + ds.split_ids("val").size() + ds.split_ids("test").size(),
              all.size());
    EXPECT_GE(ds.split_ids("test").size(), 2u);
    auto mean = ds.read_mean(), std = ds.read_std();
    ASSERT_EQ(mean.size(), 263u);
    EXPECT_NEAR(mean[3], 0.9, 0.1);  // root height of a standing adult, metres
    for (float v : std) EXPECT_GT(v, 0.f);
    for (const auto& id : all) {
        auto f = ds.read_features(id);
        auto j = ds.read_joints(id);
        EXPECT_EQ(f.dim, 263);
        EXPECT_EQ(j.n_frames, f.n_frames);  // new_joints = recover(new_joint_vecs), as HumanML3D
        auto caps = ds.read_captions(id);
        ASSERT_EQ(caps.size(), 3u);
    }
    // Windows of one take share its split.
    auto meta = nlohmann::json::parse(*ds.meta_json());
    std::map<std::string, std::string> split_of_source;
    for (const auto& clip : meta["clips"]) {
        auto [it, fresh] = split_of_source.emplace(clip["source"], clip["split"]);
        EXPECT_EQ(it->second, clip["split"].get<std::string>()) << clip["id"];
    }
    // A walk moves about a metre per second along the travel axis.
    auto j   = ds.read_joints(all.front());
    auto d   = j.at(j.n_frames - 1, 0) - j.at(0, 0);
    double v = std::hypot(d.x, d.z) / (j.n_frames / 20.0);
    EXPECT_GT(v, 0.5);
    EXPECT_LT(v, 2.5);
}

TEST(Importer, ExportedBVHReadsBackToTheSameJointsWithinOneMillimetre) {
    test::TempDir dir;
    ImportConfig c;
    c.bvh_dir = test::shared_path(kBandai);
    std::string tsv =
        "path\tcontent\tstyle\ndata/dataset-2_walk_normal_002.bvh\twalk\tnormal\n"
        "data/dataset-2_wave-both-hands_active_003.bvh\twave-both-hands\tactive\n";
    write_file_atomic(dir / "labels.tsv", tsv);
    c.labels = dir / "labels.tsv";
    c.out    = dir / "ds";
    c.quiet  = true;
    import_bvh_dataset(c);
    DatasetDir ds(c.out);
    const auto& sk = motion::t2m_skeleton();
    double worst   = 0;
    for (const auto& id : ds.split_ids("all")) {
        auto joints = ds.read_joints(id);
        io::write_bvh(dir / (id + ".bvh"), io::joints_to_bvh(joints, sk));
        io::BVHFile bvh = io::read_bvh(dir / (id + ".bvh"));
        auto back       = io::bvh_positions(bvh);
        auto hier       = io::bvh_skeleton(bvh);
        ASSERT_EQ(back.n_frames, joints.n_frames);
        for (int j = 0; j < sk.n_joints(); ++j) {
            int b = hier.find(sk.joint_names[j]);
            ASSERT_GE(b, 0) << sk.joint_names[j];
            for (int t = 0; t < joints.n_frames; ++t)
                worst = std::max(worst, motion::norm(back.at(t, b) * 0.01 - joints.at(t, j)));
        }
    }
    EXPECT_LT(worst, 1e-3) << "metres";
    std::cout << "BVH round trip max joint error " << worst * 1000 << " mm\n";
}

}  // namespace
}  // namespace phasefusion::data
