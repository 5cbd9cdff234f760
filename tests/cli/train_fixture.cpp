#include "train_fixture.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "core/atomic_file.h"
#include "io/bundle_file.h"
#include "support/shared_data.h"

namespace phasefusion::test {

namespace fs = std::filesystem;

namespace {

// Tensors whose names start with one of `prefixes`, as bytes.
std::map<std::string, std::string> tensors_with(const fs::path& file,
                                                std::initializer_list<const char*> prefixes) {
    auto r = io::BundleReader::open(file);
    std::map<std::string, std::string> out;
    for (const auto& n : r.names()) {
        bool wanted = false;
        for (const char* p : prefixes) wanted = wanted || n.rfind(p, 0) == 0;
        if (!wanted) continue;
        auto v = r.tensor(n);
        out[n] = std::string(reinterpret_cast<const char*>(v.data.data()), v.data.size());
    }
    return out;
}

}  // namespace

const fs::path& tiny_dataset() {
    static TempDir dir;
    static fs::path ds = [] {
        std::string tsv = "path\tcontent\tstyle\ttake\n";
        for (const char* f :
             {"walk_normal_002", "walk_normal_006", "walk_normal_009", "walk_normal_013", "walk_normal_016",
              "walk_normal_019", "walk_normal_023", "run_normal_004", "run_normal_012"}) {
            const std::string take(f);
            tsv += "data/dataset-2_" + take + ".bvh\t" + take.substr(0, take.find('_')) + "\tnormal\t" +
                   take + "\n";
        }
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
                        {"lambda_local", 10.0},   {"encoder_dropout", 0.1}};
    write_file_atomic(dir / "tiny.json", c.dump());
    return dir / "tiny.json";
}

std::vector<std::string> train_args(const fs::path& out, const fs::path& config) {
    return {"train-pae",  "--data",   tiny_dataset().string(), "--out",
            out.string(), "--config", config.string(),         "--no-progress"};
}

std::map<std::string, std::string> weights(const fs::path& file) {
    return tensors_with(file, {"pae."});
}

const fs::path& tiny_pae_model() {
    static TempDir dir;
    static fs::path model = [] {
        auto t = run(train_args(dir / "pae", tiny_config(dir, 20)), 300);
        EXPECT_EQ(t.exit_code, 0) << t.describe();
        return dir / "pae" / "pae.pfb";
    }();
    return model;
}

fs::path diffusion_model_dir(const TempDir& dir, const std::string& name) {
    fs::create_directories(dir / name);
    fs::copy_file(tiny_pae_model(), dir / name / "pae.pfb", fs::copy_options::overwrite_existing);
    return dir / name;
}

fs::path tiny_diffusion_config(const TempDir& dir, int steps, int d_model, int checkpoint_every) {
    nlohmann::json c = {{"d_model", d_model},     {"n_layers", 1},
                        {"n_heads", 2},           {"ff_dim", 64},
                        {"text_dim", 16},         {"text_layers", 1},
                        {"text_heads", 2},        {"text_ff_dim", 32},
                        {"diffusion_steps", 100}, {"batch_size", 4},
                        {"motion_rows", 2},       {"steps", steps},
                        {"warmup_steps", 5},      {"checkpoint_every", checkpoint_every},
                        {"validate_every", 20},   {"threads", 1}};
    write_file_atomic(dir / "tiny_diffusion.json", c.dump());
    return dir / "tiny_diffusion.json";
}

std::vector<std::string> train_diffusion_args(const fs::path& model_dir, const fs::path& config) {
    return {"train-diffusion",  "--data",   tiny_dataset().string(), "--model",
            model_dir.string(), "--config", config.string(),         "--no-progress"};
}

std::map<std::string, std::string> diffusion_weights(const fs::path& file) {
    return tensors_with(file, {"denoiser.", "text."});
}

}  // namespace phasefusion::test
