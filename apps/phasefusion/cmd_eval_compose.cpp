// `phasefusion eval-compose`: what joins, start poses, loops, fps and tempo do to generated motion.
#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "eval/composition_report.h"

namespace phasefusion::cli {

RunFn setup_eval_compose(CLI::App& app) {
    auto o     = std::make_shared<eval::CompositionReportOptions>();
    auto model = std::make_shared<std::string>(), data = std::make_shared<std::string>(),
         json = std::make_shared<std::string>();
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
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    return [o, model, data, json]() {
        o->model           = *model;
        o->data_dir        = *data;
        std::string report = eval::composition_report(*o) + "\n";
        if (json->empty())
            std::fputs(report.c_str(), stdout);
        else
            write_file_atomic(*json, report);
        return 0;
    };
}

}  // namespace phasefusion::cli
