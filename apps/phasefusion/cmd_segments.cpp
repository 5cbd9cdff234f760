#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "data/dataset_dir.h"
#include "io/distance_plot.h"
#include "phase/pae_trainer.h"
#include "phase/segments.h"

namespace phasefusion::cli {

RunFn setup_segments(CLI::App& app) {
    struct Options {
        std::string data, out, split = "all", embedding = "pose", model, plot_dir;
        std::vector<std::string> plot_ids;
        phase::SegmentConfig config;
        bool quiet = false;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--data", o->data, "Dataset folder")->required();
    app.add_option("--out", o->out, "Where to write the pool JSON: {id: [{ts, te, cost}, ...]}")->required();
    app.add_option("--split", o->split, "Split: train, val, test or all")->capture_default_str();
    app.add_option(
           "--embedding", o->embedding,
           "Per-frame features d_i: pose (normalised ric, rot6d, velocities), or model (the latent of "
           "the autoencoder in --model: DeepPhase conv latent or our PAE's sliding-window phases)")
        ->capture_default_str()
        ->check(CLI::IsMember({"pose", "model"}));
    app.add_option("--model", o->model, "Model folder for --embedding model");
    app.add_option("--pool", o->config.pool_size, "Pairs per clip (W)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1000));
    app.add_option("--min-length", o->config.min_length, "Shortest primary segment, frames")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
    app.add_option("--lambda1", o->config.lambda1, "Eq. 1: weight of ||d_ts - d_te||")->capture_default_str();
    app.add_option("--lambda2", o->config.lambda2, "Eq. 1: weight of the segment length")
        ->capture_default_str();
    app.add_option("--lambda3", o->config.lambda3, "Eq. 1: weight of ||d_te - d_T||")->capture_default_str();
    app.add_option("--plot-dir", o->plot_dir,
                   "Draw the frame-distance matrix with the chosen pairs as PNGs here");
    app.add_option("--plot", o->plot_ids, "Clip IDs to draw (default: the first two of the split)");
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    return [o]() {
        o->config.validate();
        PF_EXPECT_INPUT(o->embedding != "model" || !o->model.empty(), (Where{"", 0, "--model"}),
                        "--embedding model needs --model DIR");
        data::DatasetDir dir(o->data);
        auto ids = dir.split_ids(o->split);
        std::vector<float> mean, std;
        if (o->embedding == "pose") {
            mean = dir.read_mean();
            std  = dir.read_std();
        }
        std::set<std::string> plot(o->plot_ids.begin(), o->plot_ids.end());
        if (!o->plot_dir.empty() && plot.empty())
            for (size_t i = 0; i < std::min<size_t>(2, ids.size()); ++i) plot.insert(ids[i]);
        if (!o->plot_dir.empty()) std::filesystem::create_directories(o->plot_dir);
        nlohmann::json pool = nlohmann::json::object();
        ProgressBar bar("segments", static_cast<int64_t>(ids.size()), "clips", o->quiet);
        for (const auto& id : ids) {
            auto f = dir.read_features(id);
            int F  = 0;
            std::vector<double> d;
            if (o->embedding == "pose") {
                d = phase::pose_embedding(f, mean, std);
                F = static_cast<int>(d.size() / f.n_frames);
            } else {
                d = phase::model_frame_embedding(o->model, f.values, f.n_frames, f.dim, F);
            }
            phase::SegmentConfig c = o->config;
            c.min_length           = std::min(c.min_length, std::max(1, f.n_frames - 1));
            auto distances         = phase::distance_matrix(d, f.n_frames, F);
            auto segs              = phase::find_segments_from_distances(distances, f.n_frames, c);
            nlohmann::json list    = nlohmann::json::array();
            std::vector<io::FramePair> marks;
            for (const auto& s : segs) {
                list.push_back({{"ts", s.ts}, {"te", s.te}, {"cost", s.cost}});
                marks.push_back({s.ts, s.te});
            }
            pool[id] = list;
            if (plot.count(id)) {
                auto png = std::filesystem::path(o->plot_dir) / (id + "_" + o->embedding + ".png");
                io::write_distance_plot(png, distances, f.n_frames, marks,
                                        id + " (" + o->embedding + " embedding), best pair " +
                                            std::to_string(segs.front().ts) + "-" +
                                            std::to_string(segs.front().te));
                std::fprintf(stderr, "segments: wrote %s\n", png.string().c_str());
            }
            bar.advance(1);
        }
        bar.finish();
        write_file_atomic(o->out, pool.dump(1) + "\n");
        std::fprintf(stderr, "segments: %zu clips, pool of up to %d pairs each, written to %s\n", ids.size(),
                     o->config.pool_size, o->out.c_str());
        return 0;
    };
}

}  // namespace phasefusion::cli
