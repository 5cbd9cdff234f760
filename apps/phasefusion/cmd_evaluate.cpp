// `phasefusion evaluate`: the paper's table 1 on our data with a Guo et al. evaluator.
#include <fmt/format.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "eval/evaluation.h"
#include "io/line_plot.h"
#include "model/model_file.h"

namespace phasefusion::cli {
namespace {

template <class T>
std::vector<T> parse_list(const std::string& text, const char* flag) {
    std::vector<T> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        std::stringstream one(item);
        T v{};
        one >> v;
        PF_EXPECT_INPUT(!one.fail() && one.eof(), (Where{"", 0, flag}), "'{}' in '{}' is not a value", item,
                        text);
        out.push_back(v);
    }
    PF_EXPECT_INPUT(!out.empty(), (Where{"", 0, flag}), "empty list");
    return out;
}

// R-precision top 3 and FID of the "ours" row against a swept setting, one curve per value of the
// other setting (DDIM 10, 20, 50 against guidance; guidance 1.5, 2.5, ... against steps).
void plot_sweep(const std::string& dir, const nlohmann::json& report, const char* key, const char* other,
                const std::string& other_label) {
    std::map<double, io::LineSeries> r3, fid;
    const io::Rgb colours[] = {{40, 90, 220},  {200, 50, 50},  {50, 150, 80},
                               {220, 140, 20}, {120, 60, 170}, {20, 20, 20}};
    for (const auto& s : report["settings"])
        for (const auto& row : s["rows"])
            if (row["row"] == "ours") {
                const double o = s[other].get<double>();
                for (auto* m : {&r3, &fid}) {
                    auto& series = (*m)[o];
                    if (series.name.empty()) {
                        series.name   = fmt::format("{} {:g}", other_label, o);
                        series.colour = colours[(m->size() - 1) % 6];
                    }
                    series.x.push_back(s[key].get<double>());
                }
                r3[o].y.push_back(row["R_precision_top3"]["mean"].get<double>());
                fid[o].y.push_back(row["FID"]["mean"].get<double>());
            }
    if (r3.empty() || r3.begin()->second.x.size() < 2) return;
    auto values = [](const std::map<double, io::LineSeries>& m) {
        std::vector<io::LineSeries> v;
        for (const auto& [_, s] : m) v.push_back(s);
        return v;
    };
    io::write_line_plot(dir + "/r_precision_vs_" + std::string(key) + ".png", values(r3),
                        "R-precision (top 3) against " + std::string(key), key, "R-precision top 3");
    io::write_line_plot(dir + "/fid_vs_" + std::string(key) + ".png", values(fid),
                        "FID against " + std::string(key), key, "FID");
}

// "cut + pose (paper)", "blend 30 + pose 0.5": short enough for the plots' legend.
std::string short_label(const nlohmann::json& row) {
    if (row["row"] == "real") return "real";
    std::string s = row["blend_frames"].get<int>() == 0
                        ? std::string("cut")
                        : fmt::format("blend {}", row["blend_frames"].get<int>());
    if (row["start_pose"].get<bool>())
        s += row["pose_guidance"].is_number()
                 ? fmt::format(" + pose {:g}", row["pose_guidance"].get<double>())
                 : std::string(" + pose (paper)");
    return s;
}

// The transition table's curves around the join, one line per row: jerk (FlowMDM's crop; x is the
// centre of each jerk frame's 4 positions relative to the step) and the PAE reconstruction error.
void plot_transitions(const std::string& dir, const nlohmann::json& t) {
    if (t.is_null()) return;
    const io::Rgb colours[] = {{20, 20, 20}, {200, 50, 50}, {220, 140, 20}, {40, 90, 220}, {50, 150, 80}};
    std::vector<io::LineSeries> jerk, pae;
    const int W = t["config"]["jerk_window_frames"].get<int>();
    for (const auto& row : t["rows"]) {
        const io::Rgb c = colours[jerk.size() % 5];
        io::LineSeries s{short_label(row), {}, {}, c};
        const auto& curve = row["mean_jerk_curve"];
        for (size_t i = 0; i < curve.size(); ++i)
            if (curve[i].is_number()) {
                s.x.push_back(static_cast<double>(i) - W / 2 + 2);
                s.y.push_back(curve[i].get<double>());
            }
        jerk.push_back(s);
        if (row.contains("pae_error_curve_mm")) {
            const auto& e = row["pae_error_curve_mm"];
            io::LineSeries p{short_label(row), {}, {}, c};
            for (size_t i = 0; i < e.size(); ++i) {
                p.x.push_back(static_cast<double>(i) - static_cast<double>(e.size() / 2));
                p.y.push_back(e[i].get<double>());
            }
            pae.push_back(p);
        }
    }
    io::write_line_plot(dir + "/jerk_around_join.png", jerk,
                        "Max-joint jerk around the join (mean over joins)", "frames from the join",
                        "jerk (m / frame^3)");
    if (!pae.empty())
        io::write_line_plot(dir + "/pae_error_around_join.png", pae,
                            "PAE reconstruction error around the join (paper fig. 5)", "frames from the join",
                            "mean joint error (mm)");
}

}  // namespace

RunFn setup_evaluate(CLI::App& app) {
    struct Flags {
        std::string model, evaluator, data, split = "test", lengths = "1,3", modes = "repetition,generative",
                                            guidance = "2.5", steps = std::to_string(model::kDefaultSteps),
                                            json, markdown, plot_dir;
        eval::EvaluationOptions o;
    };
    auto f = std::make_shared<Flags>();
    app.add_option("--model", f->model, "Model file (default: the bundled model)");
    app.add_option("--evaluator", f->evaluator,
                   "Evaluator file (train-evaluator, or a converted official one)")
        ->required();
    app.add_option("--data", f->data, "Dataset with texts (POS-tagged) and features")->required();
    app.add_option("--split", f->split, "Split to evaluate on")->capture_default_str();
    app.add_option("--lengths", f->lengths,
                   "Length multiples, comma-separated (3: 3x, last window evaluated)")
        ->capture_default_str();
    app.add_option("--modes", f->modes, "repetition (phase repetition) and/or generative (chained samplings)")
        ->capture_default_str();
    app.add_option("--guidance", f->guidance, "Guidance scales, comma-separated (a sweep)")
        ->capture_default_str();
    app.add_option("--steps", f->steps, "DDIM steps, comma-separated (a sweep)")->capture_default_str();
    app.add_option("--replications", f->o.replications, "Replications (mean and 95 % interval)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    app.add_option("--max-clips", f->o.max_clips, "At most this many clips, spread over the split (0: all)")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000000));
    app.add_option("--mm-captions", f->o.mm_captions, "Captions for MultiModality")
        ->capture_default_str()
        ->check(CLI::Range(0, 10000));
    app.add_option("--mm-repeats", f->o.mm_repeats, "Samples per MultiModality caption")
        ->capture_default_str()
        ->check(CLI::Range(2, 1000));
    app.add_option("--seed", f->o.seed, "Seed of the caption draws, orders and samples")
        ->capture_default_str();
    app.add_option("--threads", f->o.threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_option("--json", f->json, "Write the report here (default: stdout)");
    app.add_option("--markdown", f->markdown, "Also write the table in the paper's layout");
    app.add_option("--plot-dir", f->plot_dir,
                   "Also draw R-precision and FID against a swept guidance or steps");
    app.add_option("--transitions", f->o.transition_pairs,
                   "Caption pairs of the split to join for the transition table (0: none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--transition-loops", f->o.transition_loops, "Captions generated as loops (seam error)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--pae", f->o.pae,
                   "PAE with its encoder (MODEL_DIR/pae.pfb) for the paper's reconstruction metric at joins "
                   "(default: the model folder's; a packed model has only the decoder)");
    app.add_option(
           "--control", f->o.control,
           "Score features of the output joints of 1x repetition takes: joints (no constraint), path "
           "(along the real clip's root path and times) or keyframe (its middle pose); docs/control.md")
        ->check(CLI::IsMember({"joints", "path", "keyframe"}));
    app.add_flag("--no-progress", f->o.quiet, "No progress bar");
    return [f]() {
        auto& o      = f->o;
        o.model      = f->model.empty() ? model::default_model_path() : std::filesystem::path(f->model);
        o.evaluator  = f->evaluator;
        o.data_dir   = f->data;
        o.split      = f->split;
        o.lengths    = parse_list<int>(f->lengths, "--lengths");
        o.modes      = parse_list<std::string>(f->modes, "--modes");
        o.guidance   = parse_list<double>(f->guidance, "--guidance");
        o.steps      = parse_list<int>(f->steps, "--steps");
        const auto r = eval::evaluate(o);
        if (f->json.empty())
            std::fputs((r.json + "\n").c_str(), stdout);
        else
            write_file_atomic(f->json, r.json + "\n");
        if (!f->markdown.empty()) write_file_atomic(f->markdown, r.markdown);
        std::fputs(r.markdown.c_str(), stderr);
        if (!f->plot_dir.empty()) {
            std::filesystem::create_directories(f->plot_dir);
            const auto j = nlohmann::json::parse(r.json);
            plot_sweep(f->plot_dir, j, "guidance", "steps", "DDIM");
            plot_sweep(f->plot_dir, j, "steps", "guidance", "guidance");
            plot_transitions(f->plot_dir, j["transitions"]);
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
