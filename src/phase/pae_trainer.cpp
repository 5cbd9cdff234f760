#include "phase/pae_trainer.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/cancel.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "core/runtime.h"
#include "core/training_resume.h"
#include "data/dataset_dir.h"
#include "io/bundle_file.h"
#include "motion/hml_layout.h"
#include "phase/adam_state.h"
#include "phase/pae_data.h"
#include "phase/pae_model.h"
#include "phase/pae_model_file.h"
#include "phase/torch_hml.h"
#include "train/distributed.h"

namespace phasefusion::phase {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kModelFile      = kPAEModelFile;
constexpr const char* kCheckpointFile = "checkpoint.pfb";
constexpr const char* kLogFile        = "train_log.jsonl";

struct Losses {
    torch::Tensor total, feature, local, global;
};

// Eq. 4 on real frames only: feature MSE + lambda_local * root-relative joints + lambda_global * FK.
// `frames` normalises the sums (default: the batch's real frames); a data-parallel rank passes the
// global batch's count, so that the ranks' losses, and so their gradients, add up to the global one.
Losses compute_losses(const torch::Tensor& pred_norm, const PAEBatch& b, const torch::Tensor& mean,
                      const torch::Tensor& std, const PAEConfig& c, const motion::HmlLayout& layout,
                      const torch::Tensor& frames = {}) {
    Losses l;
    auto m       = b.mask.unsqueeze(-1);  // [B, T, 1]
    auto n       = (frames.defined() ? frames : m.sum()) + 1e-8;
    l.feature    = ((pred_norm - b.features).pow(2) * m).sum() / (n * pred_norm.size(-1));
    l.total      = l.feature;
    auto pred    = pred_norm * std + mean;
    auto mj      = m.unsqueeze(-1);  // [B, T, 1, 1]
    auto n_joint = n * layout.n_joints * 3;
    if (c.lambda_local > 0) {
        auto d  = root_relative_joints(pred, layout) - root_relative_joints(b.raw_features, layout);
        l.local = (d.pow(2) * mj).sum() / n_joint;
        l.total = l.total + c.lambda_local * l.local;
    }
    if (c.lambda_global > 0) {
        auto d   = recover_from_ric_torch(pred, layout) - recover_from_ric_torch(b.raw_features, layout);
        l.global = (d.pow(2) * mj).sum() / n_joint;
        l.total  = l.total + c.lambda_global * l.global;
    }
    return l;
}

struct Stats {
    std::vector<float> mean, std;
};

Stats read_stats(const data::DatasetDir& dir) {
    PF_EXPECT_INPUT(dir.has_stats(), (Where{dir.root().string(), 0, "Mean.npy"}),
                    "the dataset has no Mean.npy/Std.npy; re-run 'phasefusion import' or add them");
    Stats s{dir.read_mean(), dir.read_std()};
    for (size_t k = 0; k < s.std.size(); ++k)
        PF_EXPECT_INPUT(s.std[k] > 0,
                        (Where{(dir.root() / "Std.npy").string(), 0, "column " + std::to_string(k)}),
                        "Std must be > 0");
    return s;
}

double cosine_lr(const PAEConfig& c, int step) {
    return cosine_decay(c.lr_max, c.lr_min, step, c.steps);
}

// Rows [begin, end) of a batch (a data-parallel rank's slice), padded as the whole batch is.
PAEBatch slice_batch(const PAEBatch& b, int begin, int end) {
    PAEBatch s;
    s.features      = b.features.slice(0, begin, end);
    s.raw_features  = b.raw_features.slice(0, begin, end);
    s.mask          = b.mask.slice(0, begin, end);
    s.encoder_input = b.encoder_input.slice(0, begin, end);
    s.k             = b.k.slice(0, begin, end);
    s.periodic      = b.periodic.slice(0, begin, end);
    s.lengths.assign(b.lengths.begin() + begin, b.lengths.begin() + end);
    s.ts.assign(b.ts.begin() + begin, b.ts.begin() + end);
    s.te.assign(b.te.begin() + begin, b.te.begin() + end);
    return s;
}

// With a group, rank r computes the validation batches j with j % world_size == r and the sums are
// added up over the ranks; the batches are the same as one process's.
double validate(MotionAutoencoderImpl& model, const PAEData& val, const torch::Tensor& mean,
                const torch::Tensor& std, const PAEConfig& c, const motion::HmlLayout& layout,
                train::DistributedGroup* group = nullptr) {
    torch::NoGradGuard no_grad;
    model.eval();
    double total = 0;
    int n        = 0;
    for (size_t i = 0; i < val.windows().size(); i += c.batch_size) {
        if (group && static_cast<int>(i / c.batch_size) % group->world_size() != group->rank()) continue;
        std::vector<std::pair<int, int>> items;
        for (size_t k = i; k < std::min(val.windows().size(), i + c.batch_size); ++k)
            items.emplace_back(static_cast<int>(k), 0);
        auto b = val.make_batch(items);
        auto l = compute_losses(model.reconstruct(b), b, mean, std, c, layout);
        total += l.total.item<double>() * static_cast<double>(items.size());
        n += static_cast<int>(items.size());
    }
    if (group) {
        auto sums = group->allreduce_sum({total, static_cast<double>(n)});
        total     = sums[0];
        n         = static_cast<int>(sums[1]);
    }
    model.train();
    return total / n;
}

}  // namespace

PAETrainSummary train_pae(const PAETrainOptions& o) {
    const PAEConfig& c = o.config;
    c.validate();
    torch::set_num_threads(c.threads > 0 ? c.threads : runtime_threads());
    // Joined first, so that a rank that cannot reach the others fails before loading anything.
    std::unique_ptr<train::DistributedGroup> group =
        train::DistributedGroup::join_if_parallel(o.ranks, o.dist_timeout_s, "train-pae");
    const int rank = group ? group->rank() : 0, world_size = group ? group->world_size() : 1;
    const bool is_main = rank == 0;
    PF_EXPECT_INPUT(c.batch_size >= world_size, (Where{"", 0, "batch_size"}),
                    "the global batch ({}) must be at least the number of ranks ({})", c.batch_size,
                    world_size);
    if (group && c.encoder_dropout > 0)
        log::warn("train-pae",
                  "encoder_dropout {} draws its masks per rank: {} ranks follow one process's trajectory "
                  "only in distribution, not to floating-point tolerance",
                  c.encoder_dropout, world_size);
    data::DatasetDir dir(o.data_dir);
    Stats stats = read_stats(dir);
    fs::create_directories(o.model_dir);
    if (is_main) remove_stale_temporaries(o.model_dir, {kModelFile, kCheckpointFile, kLogFile});
    const int D = static_cast<int>(stats.mean.size());
    motion::HmlLayout layout((D - 8) / 12 + 1);
    PF_EXPECT_INPUT(layout.dim == D, (Where{o.data_dir.string(), 0, "Mean.npy"}),
                    "{} columns is not a HumanML3D layout", D);

    log::info("train-pae", "loading {} and {} splits of {}", o.train_split, o.val_split, o.data_dir.string());
    PAEData train(dir, o.train_split, c, stats.mean, stats.std, c.mirror);
    PAEData val(dir, o.val_split, c, stats.mean, stats.std);
    log::info("train-pae", "{} train windows ({} clips, {} frames), {} val windows; {} short clips left out",
              train.windows().size(), train.ids().size(), train.n_frames(), val.windows().size(),
              train.n_skipped_short() + val.n_skipped_short());

    torch::manual_seed(c.seed);
    auto model = make_autoencoder(c, D);
    torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(c.lr_max));
    auto mean = torch::tensor(stats.mean), std = torch::tensor(stats.std);

    PAETrainSummary summary;
    summary.n_train_windows = static_cast<int>(train.windows().size());
    summary.n_val_windows   = static_cast<int>(val.windows().size());
    summary.world_size      = world_size;
    summary.rank            = rank;
    int step                = 0;
    double elapsed_before   = 0;
    json log_lines          = json::array();
    fs::path checkpoint     = o.model_dir / kCheckpointFile;
    if (fs::exists(checkpoint) && !o.restart) {
        io::BundleReader r = io::BundleReader::open(checkpoint);
        json j             = json::parse(r.json());
        PF_EXPECT_INPUT(
            same_training(json::parse(c.to_json()), j["config"]), (Where{checkpoint.string(), 0, "config"}),
            "the checkpoint was trained with another configuration; pass --restart to start over or "
            "use the same --config");
        // Checkpoints from before the split was recorded were all trained on "train".
        const std::string was = j["training"].value("train_split", std::string("train"));
        PF_EXPECT_INPUT(was == o.train_split, (Where{checkpoint.string(), 0, "train_split"}),
                        "the checkpoint was trained on split '{}', not '{}'; pass --restart to start over",
                        was, o.train_split);
        for (auto& p : model->named_parameters()) load_tensor(r, "pae." + p.key(), p.value());
        restore_adam_moments<torch::optim::AdamParamState>(r, optimizer, model->parameters(),
                                                           j["training"]["step"].get<int64_t>());
        step                 = j["training"]["step"].get<int>();
        elapsed_before       = j["training"]["seconds"].get<double>();
        log_lines            = j["training"].value("log", json::array());
        summary.resumed_from = step;
        log::info("train-pae", "resuming from step {} ({:.0f} s trained)", step, elapsed_before);
    }
    if (group) {
        // Every rank must resume from the same checkpoint (one model folder, shared or copied), and
        // starts from rank 0's weights whatever it initialised or read.
        const double sum = group->allreduce_sum({static_cast<double>(step)})[0];
        PF_EXPECT_INPUT(sum == static_cast<double>(step) * world_size, (Where{checkpoint.string(), 0, ""}),
                        "rank {} resumes from step {} but the ranks' steps add up to {}: every rank needs "
                        "the same --out folder (shared, or a copy of rank 0's checkpoint)",
                        rank, step, sum);
        group->broadcast_from_main(model->parameters());
    }

    auto save_checkpoint = [&](double seconds) {
        auto opt = adam_moments<torch::optim::AdamParamState>(optimizer, model->parameters());
        write_pae_model(
            checkpoint, *model, c, stats.mean, stats.std,
            json{{"step", step}, {"seconds", seconds}, {"train_split", o.train_split}, {"log", log_lines}}
                .dump(),
            opt);
    };

    const auto start = std::chrono::steady_clock::now();
    auto now_s       = [&] {
        return elapsed_before +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    ProgressBar bar("train-pae", c.steps, "it", o.quiet || !is_main);
    bar.resume_at(step);
    double ema = 0;
    model->train();
    const auto params = model->parameters();
    if (group) group->watch(params);  // buckets start their all-reduce during backward
    while (step < c.steps) {
        const bool over_budget = c.time_budget_s > 0 && now_s() >= c.time_budget_s;
        if (!group) {
            if (over_budget) break;
            throw_if_cancelled();
        }
        const uint64_t seed = step_seed(c.seed, step);
        torch::manual_seed(seed);  // dropout masks come from torch's generator
        std::mt19937_64 rng(seed);
        // Every rank draws the whole global batch (cheap) and computes its slice of it.
        PAEBatch batch = train.sample_batch(c.batch_size, rng);
        torch::Tensor frames;  // the global batch's real frames, the loss's normaliser
        if (group) {
            frames                    = batch.mask.sum();
            const train::BatchSlice s = train::batch_slice(c.batch_size, rank, world_size);
            batch                     = slice_batch(batch, s.begin, s.end);
        }
        for (auto& g : optimizer.param_groups())
            static_cast<torch::optim::AdamOptions&>(g.options()).lr(cosine_lr(c, step));
        optimizer.zero_grad();
        Losses l = compute_losses(model->reconstruct(batch), batch, mean, std, c, layout, frames);
        l.total.backward();
        double loss = l.total.item<double>();
        if (group) {
            // The stop decisions travel with the gradients, so every rank stops at the same step.
            std::vector<double> sums = {loss, over_budget ? 1.0 : 0.0, cancel_requested() ? 1.0 : 0.0};
            group->allreduce_gradients(params, sums);
            loss = sums[0];
            if (sums[2] > 0)
                throw Error(ErrorKind::Cancelled, Where{},
                            fmt::format("interrupted (rank {} of {}); the last checkpoint is kept", rank,
                                        world_size));
            if (sums[1] > 0) break;
        }
        optimizer.step();
        ++step;
        PF_CHECK(std::isfinite(loss), "training diverged at step {} (loss {})", step, loss);
        ema = step == summary.resumed_from + 1 ? loss : 0.98 * ema + 0.02 * loss;
        bar.advance(1, fmt::format("loss {:.4f}", ema));
        if (step % c.validate_every == 0 || step == c.steps) {
            double v = validate(*model, val, mean, std, c, layout, group.get());
            log_lines.push_back({{"step", step},
                                 {"seconds", now_s()},
                                 {"train_loss", ema},
                                 {"val_loss", v},
                                 {"lr", cosine_lr(c, step)}});
            summary.val_loss = v;
            if (is_main) write_jsonl_atomic(o.model_dir / kLogFile, log_lines);
        }
        if (step % c.checkpoint_every == 0 && is_main) save_checkpoint(now_s());
    }
    bar.finish();
    summary.val_loss   = validate(*model, val, mean, std, c, layout, group.get());
    summary.steps      = step;
    summary.seconds    = now_s();
    summary.train_loss = ema;
    if (group) {
        summary.allreduce_buckets        = static_cast<int>(group->stats().n_buckets);
        summary.allreduce_bytes_per_step = group->stats().bytes_per_call;
        summary.allreduce_seconds        = group->stats().seconds;
    }
    if (!is_main) return summary;
    save_checkpoint(summary.seconds);
    write_pae_model(o.model_dir / kModelFile, *model, c, stats.mean, stats.std,
                    json{{"step", step},
                         {"seconds", summary.seconds},
                         {"data", fs::absolute(o.data_dir).string()},
                         {"train_split", o.train_split},
                         {"val_loss", summary.val_loss},
                         {"log", log_lines}}
                        .dump());
    return summary;
}

ReconReport evaluate_pae(const fs::path& model_dir, const fs::path& data_dir, const std::string& split,
                         int n_worst) {
    PAEModelFile lm = load_pae_model(model_dir);
    torch::set_num_threads(runtime_threads());
    data::DatasetDir dir(data_dir);
    const int D = static_cast<int>(lm.mean.size());
    motion::HmlLayout layout((D - 8) / 12 + 1);
    // The model's own statistics normalise, whatever the dataset folder holds.
    PAEData data(dir, split, lm.config, lm.mean, lm.std);
    auto mean = torch::tensor(lm.mean), std = torch::tensor(lm.std);
    torch::NoGradGuard no_grad;
    lm.model->eval();
    ReconReport report;
    std::map<int, std::pair<double, long long>> per_clip;  // clip -> (sum of frame errors, frames)
    double sum_local = 0, sum_global = 0, sum_mse = 0, sum_periodic = 0;
    long long n_frames = 0, n_periodic = 0;
    const auto& windows = data.windows();
    for (size_t i = 0; i < windows.size(); i += 32) {
        std::vector<std::pair<int, int>> items;
        for (size_t k = i; k < std::min(windows.size(), i + 32); ++k)
            items.emplace_back(static_cast<int>(k), 0);
        auto b       = data.make_batch(items);
        auto pn      = lm.model->reconstruct(b);
        auto pred    = pn * std + mean;
        auto e_local = (root_relative_joints(pred, layout) - root_relative_joints(b.raw_features, layout))
                           .norm(2, -1)
                           .mean(-1);  // [B, T]
        auto e_global =
            (recover_from_ric_torch(pred, layout) - recover_from_ric_torch(b.raw_features, layout))
                .norm(2, -1)
                .mean(-1);
        auto mse      = (pn - b.features).pow(2).mean(-1);
        auto per_mask = b.periodic.to(torch::kDouble) * b.mask.to(torch::kDouble);  // [B, T]
        for (size_t k = 0; k < items.size(); ++k) {
            int len  = b.lengths[k];
            double l = e_local[k].slice(0, 0, len).sum().item<double>();
            sum_periodic += (e_local[k] * per_mask[k]).sum().item<double>();
            n_periodic += static_cast<long long>(per_mask[k].sum().item<double>());
            sum_local += l;
            sum_global += e_global[k].slice(0, 0, len).sum().item<double>();
            sum_mse += mse[k].slice(0, 0, len).sum().item<double>();
            n_frames += len;
            auto& pc = per_clip[windows[items[k].first].clip];
            pc.first += l;
            pc.second += len;
        }
    }
    report.clips             = static_cast<int>(data.ids().size());
    report.frames            = n_frames;
    const double frames      = static_cast<double>(n_frames);
    report.mpjpe_mm          = 1000.0 * sum_local / frames;
    report.global_mpjpe_mm   = 1000.0 * sum_global / frames;
    report.feature_mse       = sum_mse / frames;
    report.periodic_fraction = static_cast<double>(n_periodic) / frames;
    report.mpjpe_periodic_mm = n_periodic > 0 ? 1000.0 * sum_periodic / static_cast<double>(n_periodic) : 0;
    report.mpjpe_ramp_mm     = n_frames > n_periodic ? 1000.0 * (sum_local - sum_periodic) /
                                                       static_cast<double>(n_frames - n_periodic)
                                                     : 0;
    for (const auto& [clip, e] : per_clip)
        report.worst.emplace_back(data.ids()[clip], 1000.0 * e.first / static_cast<double>(e.second));
    std::sort(report.worst.begin(), report.worst.end(), [](auto& a, auto& b) { return a.second > b.second; });
    if (static_cast<int>(report.worst.size()) > n_worst) report.worst.resize(n_worst);
    return report;
}

std::vector<double> model_frame_embedding(const fs::path& model, const std::vector<float>& features, int T,
                                          int D, int& dim, int half_window) {
    const fs::path path = fs::is_directory(model) ? model / kModelFile : model;
    PAEModelFile lm     = load_pae_model(path);
    PF_EXPECT_INPUT(static_cast<int>(lm.mean.size()) == D, (Where{path.string(), 0, "stats.motion_mean"}),
                    "the model has {} feature columns, the data {}", lm.mean.size(), D);
    torch::NoGradGuard no_grad;
    lm.model->eval();
    std::vector<float> norm(features.size());
    for (size_t i = 0; i < features.size(); ++i) norm[i] = (features[i] - lm.mean[i % D]) / lm.std[i % D];
    auto x =
        torch::from_blob(norm.data(), {1, T, D}, torch::kFloat).transpose(1, 2).contiguous();  // [1, D, T]
    torch::Tensor d;                                                                           // [T, dim]
    if (lm.config.kind == PAEKind::DeepPhase) {
        d = std::static_pointer_cast<DeepPhaseAEImpl>(lm.model)->latent(x)[0].transpose(0, 1);
    } else {
        auto& pae   = static_cast<PeriodicPAEImpl&>(*lm.model);
        const int L = lm.config.encoder_frames;
        std::vector<torch::Tensor> windows;
        for (int t = 0; t < T; ++t) {
            int a = std::max(0, t - half_window), b = std::min(T - 1, t + half_window);
            auto w = x.index(
                {torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(a, b + 1)});
            windows.push_back(
                torch::nn::functional::interpolate(w, torch::nn::functional::InterpolateFuncOptions()
                                                          .size(std::vector<int64_t>{L})
                                                          .mode(torch::kLinear)
                                                          .align_corners(true))[0]);
        }
        auto p     = pae.encode(torch::stack(windows));  // [T, M] each
        auto angle = 2 * M_PI * p.phase;
        d = torch::cat({p.amplitude * torch::sin(angle), p.amplitude * torch::cos(angle), p.offset}, 1);
    }
    d   = d.to(torch::kDouble).contiguous();
    dim = static_cast<int>(d.size(1));
    return {d.data_ptr<double>(), d.data_ptr<double>() + d.numel()};
}

}  // namespace phasefusion::phase
