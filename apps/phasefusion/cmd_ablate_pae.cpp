#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "pae_flags.h"
#include "phase/pae_trainer.h"

namespace phasefusion::cli {

RunFn setup_ablate_pae(CLI::App& app) {
    struct Options {
        std::string data, out, split = "test", only;
        bool quiet = false;
    };
    auto o     = std::make_shared<Options>();
    auto flags = std::make_shared<PAEFlags>();
    app.add_option("--data", o->data, "Dataset folder")->required();
    app.add_option("--out", o->out, "Folder for one model folder per variant and ablation.json")->required();
    app.add_option("--split", o->split, "Split the table is measured on")->capture_default_str();
    app.add_option("--only", o->only, "Comma-separated variant names to run (default: all)");
    flags->add_to(app);
    app.add_flag("--no-progress", o->quiet, "No progress bars");
    return [o, flags]() {
        phase::PAEConfig base = flags->resolve();
        struct Variant {
            std::string name;
            phase::PAEConfig config;
        };
        std::vector<Variant> variants;
        auto add = [&](std::string name, auto edit) {
            phase::PAEConfig c = base;
            edit(c);
            c.validate();
            if (o->only.empty() || ("," + o->only + ",").find("," + name + ",") != std::string::npos)
                variants.push_back({std::move(name), c});
        };
        add("paper", [](phase::PAEConfig&) {});
        add("max_freq_8", [](phase::PAEConfig& c) { c.max_frequency = 8; });
        add("sin_only", [](phase::PAEConfig& c) { c.sin_only = true; });
        add("phases_256", [](phase::PAEConfig& c) { c.n_phases = 256; });
        add("deepphase", [](phase::PAEConfig& c) { c.kind = phase::PAEKind::DeepPhase; });
        std::filesystem::create_directories(o->out);
        nlohmann::json rows = nlohmann::json::array();
        std::printf("%-12s %8s %8s %12s %12s %10s\n", "variant", "steps", "seconds", "mpjpe_mm", "global_mm",
                    "feat_mse");
        for (const auto& v : variants) {
            phase::PAETrainOptions t;
            t.data_dir  = o->data;
            t.model_dir = std::filesystem::path(o->out) / v.name;
            t.config    = v.config;
            t.quiet     = o->quiet;
            log::info("ablate-pae", "training {}", v.name);
            auto s = phase::train_pae(t);
            auto r = phase::evaluate_pae(t.model_dir, o->data, o->split, 3);
            std::printf("%-12s %8d %8.0f %12.2f %12.2f %10.5f\n", v.name.c_str(), s.steps, s.seconds,
                        r.mpjpe_mm, r.global_mpjpe_mm, r.feature_mse);
            std::fflush(stdout);
            rows.push_back({{"variant", v.name},
                            {"steps", s.steps},
                            {"seconds", s.seconds},
                            {"split", o->split},
                            {"mpjpe_mm", r.mpjpe_mm},
                            {"global_mpjpe_mm", r.global_mpjpe_mm},
                            {"feature_mse", r.feature_mse},
                            {"clips", r.clips}});
            write_file_atomic(std::filesystem::path(o->out) / "ablation.json", rows.dump(1) + "\n");
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
