#include "train_fixture.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "support/shared_data.h"

namespace phasefusion::test {

namespace fs = std::filesystem;

const fs::path& tiny_dataset() {
    static TempDir dir;
    static fs::path ds = [] {
        std::string tsv = "path\tcontent\tstyle\ttake\n";
        for (const char* f :
             {"walk_normal_002", "walk_normal_006", "walk_normal_009", "walk_normal_013", "walk_normal_016",
              "walk_normal_019", "walk_normal_023", "run_normal_004", "run_normal_012"})
            tsv += std::string("data/dataset-2_") + f + ".bvh\tx\ty\t" + f + "\n";
        write_file_atomic(dir / "labels.tsv", tsv);
        auto r = run({"import", "--bvh", shared_path("data/bandai/dataset-2").string(), "--labels",
                      (dir / "labels.tsv").string(), "--out", (dir / "ds").string(), "--no-progress"});
        EXPECT_EQ(r.exit_code, 0) << r.describe();
        return dir / "ds";
    }();
    return ds;
}

fs::path tiny_config(const TempDir& dir, int steps, int checkpoint_every) {
    nlohmann::json c = {{"n_phases", 8},          {"encoder_hidden", 32},
                        {"encoder_channels", 4},  {"encoder_frames", 16},
                        {"decoder_channels", 16}, {"window_frames", 32},
                        {"window_stride", 16},    {"batch_size", 4},
                        {"steps", steps},         {"checkpoint_every", checkpoint_every},
                        {"validate_every", 50},   {"threads", 1},
                        {"lambda_local", 10.0}};
    write_file_atomic(dir / "tiny.json", c.dump());
    return dir / "tiny.json";
}

std::vector<std::string> train_args(const fs::path& out, const fs::path& config) {
    return {"train-pae",  "--data",   tiny_dataset().string(), "--out",
            out.string(), "--config", config.string(),         "--no-progress"};
}

std::map<std::string, std::string> weights(const fs::path& file) {
    auto r = io::BundleReader::open(file);
    std::map<std::string, std::string> out;
    for (const auto& n : r.names()) {
        if (n.rfind("pae.", 0) != 0) continue;
        auto v = r.tensor(n);
        out[n] = std::string(reinterpret_cast<const char*>(v.data.data()), v.data.size());
    }
    return out;
}

}  // namespace phasefusion::test
