#include <cstdio>

#include "command.h"
#include "data/dataset_merge.h"

namespace phasefusion::cli {

RunFn setup_merge(CLI::App& app) {
    auto c      = std::make_shared<data::MergeConfig>();
    auto inputs = std::make_shared<std::vector<std::string>>();
    auto out    = std::make_shared<std::string>();
    app.add_option("--in", *inputs, "A dataset folder to merge (repeat: at least two)")->required();
    app.add_option("--out", *out, "Dataset folder to create")->required();
    app.add_flag("--force", c->overwrite, "Replace the output folder if it exists");
    return [c, inputs, out]() {
        for (const auto& i : *inputs) c->inputs.emplace_back(i);
        c->out = *out;
        auto s = data::merge_datasets(*c);
        for (const auto& [src, n] : s.source_clips)
            std::fprintf(stderr, "merge: %zu clips from %s\n", n, src.c_str());
        std::fprintf(stderr, "merge: %zu clips, %lld feature frames; train %zu, val %zu, test %zu\n",
                     s.n_clips, s.n_feature_frames, s.split_clips["train"], s.split_clips["val"],
                     s.split_clips["test"]);
        std::fprintf(stdout, "%s\n", c->out.string().c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
