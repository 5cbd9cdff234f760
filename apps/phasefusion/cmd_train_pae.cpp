#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "distributed_flags.h"
#include "pae_flags.h"
#include "phase/pae_trainer.h"

namespace phasefusion::cli {

RunFn setup_train_pae(CLI::App& app) {
    auto o     = std::make_shared<phase::PAETrainOptions>();
    auto flags = std::make_shared<PAEFlags>();
    auto dist  = std::make_shared<DistributedFlags>();
    auto data = std::make_shared<std::string>(), out = std::make_shared<std::string>();
    app.add_option("--data", *data, "Dataset folder (HumanML3D layout, with Mean.npy/Std.npy)")->required();
    app.add_option("--out", *out, "Model folder: pae.pfb, checkpoint.pfb, train_log.jsonl")->required();
    flags->add_to(app);
    // The test split stays held out: training on it would make recon's test figures meaningless.
    app.add_option("--train-split", o->train_split,
                   "Split to train on (train_val: train + val, for a final model)")
        ->check(CLI::IsMember({"train", "train_val"}));
    app.add_option("--val-split", o->val_split, "Split for the validation loss")
        ->check(CLI::IsMember({"val", "train", "train_val"}));
    app.add_flag("--restart", o->restart, "Ignore an existing checkpoint in --out and start over");
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    dist->add_to(app);
    return [o, flags, dist, data, out]() {
        o->data_dir  = *data;
        o->model_dir = *out;
        o->config    = flags->resolve();
        if (dist->launches()) return train::run_local_ranks(dist->nproc, "train-pae");
        o->ranks          = dist->ranks();
        o->dist_timeout_s = dist->timeout_s;
        auto s            = phase::train_pae(*o);
        if (s.rank != 0) return 0;
        std::fprintf(
            stderr,
            "train-pae: %d steps (resumed from %d) in %.0f s; train loss %.4f, val loss %.4f; %d train "
            "windows, %d val windows%s; model %s/pae.pfb\n",
            s.steps, s.resumed_from, s.seconds, s.train_loss, s.val_loss, s.n_train_windows, s.n_val_windows,
            distributed_summary(s).c_str(), o->model_dir.string().c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
