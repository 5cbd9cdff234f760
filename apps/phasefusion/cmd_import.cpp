#include <fmt/format.h>

#include <cstdio>

#include "command.h"
#include "core/runtime.h"
#include "data/importer.h"

namespace phasefusion::cli {

RunFn setup_import(CLI::App& app) {
    auto c   = std::make_shared<data::ImportConfig>();
    auto bvh = std::make_shared<std::string>(), labels = std::make_shared<std::string>(),
         out = std::make_shared<std::string>();
    app.add_option("--bvh", *bvh, "Folder of BVH files (paths in the labels file are relative to it)")
        ->required();
    app.add_option("--labels", *labels,
                   "Labels TSV: a header line, then the BVH path in the first column and label columns "
                   "(description | content, style, take)")
        ->required();
    app.add_option("--out", *out, "Dataset folder to create (HumanML3D layout)")->required();
    app.add_option("--rig", c->rig, "Rig map: auto, bandai, cc_base, cmu, mixamo, smpl, or a map file")
        ->capture_default_str();
    app.add_option("--fps", c->fps, "Target frame rate")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 1000.0));
    app.add_option("--max-seconds", c->max_seconds,
                   "Cut longer takes into windows of at most this length (0: never)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1e6));
    app.add_option("--min-seconds", c->min_seconds, "Skip takes shorter than this")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1e6));
    app.add_option("--val", c->splits.val_fraction, "Fraction of takes per label cell for validation")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 0.9));
    app.add_option("--test", c->splits.test_fraction, "Fraction of takes per label cell for test")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 0.9));
    app.add_option("--threads", c->threads, "Worker threads (default: all cores)")->check(CLI::Range(0, 256));
    app.add_flag("--force", c->overwrite, "Replace the output folder if it exists");
    app.add_flag("--strict", c->strict, "Fail (writing nothing) if any file cannot be imported");
    app.add_flag("--no-progress", c->quiet, "No progress bar");
    return [c, bvh, labels, out]() {
        c->bvh_dir = *bvh;
        c->labels  = *labels;
        c->out     = *out;
        auto s     = data::import_bvh_dataset(*c);
        std::fprintf(stderr,
                     "import: %zu clips (%zu takes of %zu files), %lld frames at %.4g fps (%.1f s), %lld "
                     "feature frames\n",
                     s.n_clips, s.n_takes, s.n_rows, s.n_joint_frames, c->fps, s.seconds_of_motion,
                     s.n_feature_frames);
        std::string splits, rigs;
        for (const auto& [k, v] : s.split_clips) splits += fmt::format(" {} {}", k, v);
        for (const auto& [k, v] : s.rigs) rigs += fmt::format(" {} {}", k, v);
        std::fprintf(stderr, "import: splits:%s; rigs:%s; wall %.1f s; %zu skipped\n", splits.c_str(),
                     rigs.c_str(), s.wall_seconds, s.skipped.size());
        for (const auto& [file, why] : s.skipped)
            std::fprintf(stderr, "import: skipped %s: %s\n", file.c_str(), why.c_str());
        if (s.n_zero_std_groups)
            std::fprintf(stderr,
                         "import: %d feature group(s) never vary in the train split; their Std is set to 1\n",
                         s.n_zero_std_groups);
        std::fprintf(stdout, "%s\n", c->out.string().c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
