#include <cstdio>

#include "command.h"
#include "core/atomic_file.h"
#include "eval/generation_report.h"

namespace phasefusion::cli {

RunFn setup_eval_generate(CLI::App& app) {
    auto o     = std::make_shared<eval::GenerationReportOptions>();
    auto model = std::make_shared<std::string>(), data = std::make_shared<std::string>(),
         json = std::make_shared<std::string>();
    app.add_option("--model", *model, "Model file (or MODEL_DIR)")->required();
    app.add_option("--data", *data, "The dataset it was trained on")->required();
    app.add_option("--split", o->split, "Split whose labels and clips to compare with")
        ->capture_default_str();
    app.add_option("--frames", o->n_frames, "Frames per generated motion")
        ->capture_default_str()
        ->check(CLI::Range(2, 72000));
    app.add_option("--seeds", o->seeds, "Generated motions per label")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    app.add_option("--seed", o->seed, "First seed")->capture_default_str();
    app.add_option("--guidance", o->guidance, "Guidance scale")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 20.0));
    app.add_option("--steps", o->steps, "DDIM steps")->capture_default_str()->check(CLI::Range(1, 1000));
    app.add_option("--max-labels", o->max_labels, "At most this many labels, spread over the list (0: all)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100000));
    app.add_option("--prompt", o->prompts, "A free-form prompt to find the nearest real clip for (repeat)");
    app.add_option("--threads", o->threads, "Threads (default: all cores)")->check(CLI::Range(1, 256));
    app.add_option("--json", *json, "Write the report here (default: stdout)");
    app.add_flag("--no-progress", o->quiet, "No progress bar");
    return [o, model, data, json]() {
        o->model           = *model;
        o->data_dir        = *data;
        std::string report = eval::generation_report(*o) + "\n";
        if (json->empty())
            std::fputs(report.c_str(), stdout);
        else
            write_file_atomic(*json, report);
        return 0;
    };
}

}  // namespace phasefusion::cli
