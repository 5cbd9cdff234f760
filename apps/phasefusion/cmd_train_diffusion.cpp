#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "diffusion/diffusion_config.h"
#include "diffusion/diffusion_trainer.h"
#include "distributed_flags.h"

namespace phasefusion::cli {

namespace {

struct TrainDiffusionFlags {
    std::string data, model, config_file, text_encoder, clip, vocab;
    int steps = 0, batch = 0, seed = -1, threads = 0;
    double time_budget = -1, lr = 0;
    bool paper = false;
};

}  // namespace

RunFn setup_train_diffusion(CLI::App& app) {
    auto f    = std::make_shared<TrainDiffusionFlags>();
    auto o    = std::make_shared<diffusion::DiffusionTrainOptions>();
    auto dist = std::make_shared<DistributedFlags>();
    app.add_option("--data", f->data, "Dataset folder (HumanML3D layout) with train/val splits and texts/")
        ->required();
    app.add_option("--model", f->model,
                   "Model folder holding pae.pfb (frozen); gets diffusion.pfb, diffusion_checkpoint.pfb, "
                   "diffusion_log.jsonl")
        ->required();
    app.add_option("--config", f->config_file, "Diffusion config JSON; flags override its fields");
    app.add_flag("--paper", f->paper,
                 "Start from the paper's configuration (8 layers, 512-d) instead of the CPU one");
    app.add_option("--text-encoder", f->text_encoder,
                   "builtin (trained jointly) or clip (frozen CLIP ViT-B/32)")
        ->check(CLI::IsMember({"builtin", "clip"}));
    app.add_option("--clip", f->clip, "CLIP archive (ViT-B-32.pt) for --text-encoder clip");
    app.add_option("--vocab", f->vocab,
                   "CLIP BPE vocabulary (bpe_simple_vocab_16e6.txt.gz) for --text-encoder clip");
    app.add_option("--steps", f->steps, "Training steps (cosine learning-rate schedule length)")
        ->check(CLI::Range(1, 100000000));
    app.add_option("--time-budget", f->time_budget, "Stop after this many seconds of training (0: no limit)")
        ->check(CLI::Range(0.0, 1e8));
    app.add_option("--batch", f->batch, "Batch size")->check(CLI::Range(1, 4096));
    app.add_option("--lr", f->lr, "Peak learning rate")->check(CLI::Range(1e-8, 1.0));
    app.add_option("--seed", f->seed, "Random seed")->check(CLI::Range(0, 1 << 30));
    app.add_option("--threads", f->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_flag("--restart", o->restart, "Ignore an existing checkpoint in --model and start over");
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    dist->add_to(app);
    return [f, o, dist]() {
        diffusion::DiffusionConfig c =
            f->paper ? diffusion::DiffusionConfig::paper() : diffusion::DiffusionConfig{};
        if (!f->config_file.empty())
            c = diffusion::DiffusionConfig::from_json(read_file(f->config_file), f->config_file);
        if (!f->text_encoder.empty()) c.text_encoder = f->text_encoder;
        if (f->steps > 0) c.steps = f->steps;
        if (f->time_budget >= 0) c.time_budget_s = f->time_budget;
        if (f->batch > 0) c.batch_size = f->batch;
        if (f->lr > 0) c.lr_max = f->lr;
        if (f->seed >= 0) c.seed = f->seed;
        if (f->threads > 0) c.threads = f->threads;
        c.validate();
        if (c.text_encoder == "clip") {
            PF_EXPECT_INPUT(
                !f->clip.empty() && !f->vocab.empty(), (Where{"", 0, "--clip"}),
                "--text-encoder clip needs --clip ViT-B-32.pt and --vocab bpe_simple_vocab_16e6.txt.gz");
            o->clip = {f->clip, f->vocab};
        }
        o->data_dir  = f->data;
        o->model_dir = f->model;
        o->config    = c;
        if (dist->launches()) return train::run_local_ranks(dist->nproc, "train-diffusion");
        o->ranks          = dist->ranks();
        o->dist_timeout_s = dist->timeout_s;
        auto s            = diffusion::train_diffusion(*o);
        if (s.rank != 0) return 0;
        std::fprintf(
            stderr,
            "train-diffusion: %d steps (resumed from %d) in %.0f s; train loss %.4f, val loss %.4f; %d "
            "train samples, %d val samples, %d words, %lld parameters%s; model %s/diffusion.pfb\n",
            s.steps, s.resumed_from, s.seconds, s.train_loss, s.val_loss, s.n_train_samples, s.n_val_samples,
            s.vocabulary_size, s.n_parameters, distributed_summary(s).c_str(), o->model_dir.string().c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
