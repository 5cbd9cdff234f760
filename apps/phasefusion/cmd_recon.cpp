#include <cstdio>
#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "phase/pae_trainer.h"

namespace phasefusion::cli {

RunFn setup_recon(CLI::App& app) {
    struct Options {
        std::string data, model, split = "test", json;
        int worst = 5;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--data", o->data, "Dataset folder")->required();
    app.add_option("--model", o->model, "Model folder (or a pae.pfb file)")->required();
    app.add_option("--split", o->split, "Split to evaluate: train, val, test or all")
        ->capture_default_str()
        ->check(CLI::IsMember({"train", "val", "test", "all"}));
    app.add_option("--json", o->json, "Also write the report as JSON here");
    app.add_option("--worst", o->worst, "How many worst clips to list")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000));
    return [o]() {
        auto r = phase::evaluate_pae(o->model, o->data, o->split, o->worst);
        std::printf("split %s: %d clips, %lld frames\n", o->split.c_str(), r.clips, r.frames);
        std::printf("MPJPE root-relative %.2f mm, global %.2f mm, feature MSE (normalised) %.5f\n",
                    r.mpjpe_mm, r.global_mpjpe_mm, r.feature_mse);
        std::printf("  inside the primary segments %.2f mm (%.0f%% of frames), on the ramps %.2f mm\n",
                    r.mpjpe_periodic_mm, 100.0 * r.periodic_fraction, r.mpjpe_ramp_mm);
        for (const auto& [id, mm] : r.worst) std::printf("  worst: %s %.2f mm\n", id.c_str(), mm);
        if (!o->json.empty()) {
            nlohmann::json worst = nlohmann::json::array();
            for (const auto& [id, mm] : r.worst) worst.push_back({{"id", id}, {"mpjpe_mm", mm}});
            nlohmann::json j = {{"split", o->split},
                                {"clips", r.clips},
                                {"frames", r.frames},
                                {"mpjpe_mm", r.mpjpe_mm},
                                {"global_mpjpe_mm", r.global_mpjpe_mm},
                                {"mpjpe_periodic_mm", r.mpjpe_periodic_mm},
                                {"mpjpe_ramp_mm", r.mpjpe_ramp_mm},
                                {"periodic_fraction", r.periodic_fraction},
                                {"feature_mse", r.feature_mse},
                                {"worst", worst}};
            write_file_atomic(o->json, j.dump(1) + "\n");
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
