// `phasefusion eval-compose`: what joins, start poses, loops, fps and tempo do to generated motion.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "eval/composition_report.h"
#include "io/line_plot.h"

namespace phasefusion::cli {

RunFn setup_eval_compose(CLI::App& app) {
    auto o     = std::make_shared<eval::CompositionReportOptions>();
    auto model = std::make_shared<std::string>(), data = std::make_shared<std::string>(),
         json = std::make_shared<std::string>(), plot = std::make_shared<std::string>();
    app.add_option("--model", *model, "Model file (or MODEL_DIR)")->required();
    app.add_option("--data", *data, "A dataset of real motion (its joints are the reference rows)")
        ->required();
    app.add_option("--split", o->split, "Split of the real clips and start poses")->capture_default_str();
    app.add_option("--seeds", o->seeds, "Seeds per prompt pair")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    app.add_option("--steps", o->steps, "DDIM steps")->capture_default_str()->check(CLI::Range(1, 1000));
    app.add_option("--jerk-window", o->jerk_window, "Frames around a join for Peak Jerk / Area Under Jerk")
        ->capture_default_str()
        ->check(CLI::Range(8, 400));
    app.add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_option("--json", *json, "Write the report here (default: stdout)");
    app.add_option("--plot", *plot, "Also draw the mean jerk around the joins, ours against real, as a PNG");
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    return [o, model, data, json, plot]() {
        o->model           = *model;
        o->data_dir        = *data;
        std::string report = eval::composition_report(*o) + "\n";
        if (json->empty())
            std::fputs(report.c_str(), stdout);
        else
            write_file_atomic(*json, report);
        if (!plot->empty()) {
            const auto r = nlohmann::json::parse(report);
            const int B  = r["defaults"]["blend_frames"].get<int>();
            // (report key, legend, colour); "" keys name the reference rows.
            struct Row {
                std::string key, legend;
                io::Rgb colour;
            };
            const std::vector<Row> rows = {{"real", "real", {20, 20, 20}},
                                           {"unjoined", "generated, no join", {150, 150, 150}},
                                           {"no pose, blend 0", "cut, no pose", {220, 140, 20}},
                                           {"pose guidance 0.5, blend 0", "cut, pose", {200, 50, 50}},
                                           {fmt::format("pose guidance paper, blend {}", B),
                                            fmt::format("blend {}, paper", B),
                                            {50, 150, 80}},
                                           {fmt::format("pose guidance 0.5, blend {}", B),
                                            fmt::format("blend {}, default", B),
                                            {40, 90, 220}}};
            std::vector<io::LineSeries> series;
            for (const auto& row : rows) {
                const auto& v = row.key == "real"       ? r["real"]
                                : row.key == "unjoined" ? r["transitions"]["generated_without_join"]
                                                        : r["transitions"]["variants"][row.key];
                io::LineSeries s{row.legend, {}, {}, row.colour};
                const auto& curve = v["mean_jerk_curve"];
                const int half    = static_cast<int>(curve.size() + 3) / 2;
                for (size_t i = 0; i < curve.size(); ++i) {
                    s.x.push_back(static_cast<double>(i) - half);
                    s.y.push_back(curve[i].is_number() ? curve[i].get<double>() : NAN);
                }
                series.push_back(std::move(s));
            }
            io::write_line_plot(*plot, series, "Max joint jerk around a join (mean over joins, 20 fps)",
                                "jerk frame - join (frames)", "jerk (m / frame^3)");
        }
        return 0;
    };
}

}  // namespace phasefusion::cli
