#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "command.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "io/line_plot.h"

namespace phasefusion::cli {

// Loss curves of a training log (train-pae's train_log.jsonl or train-diffusion's
// diffusion_log.jsonl: one JSON object a line with "step", "train_loss", "val_loss").
RunFn setup_plot_loss(CLI::App& app) {
    struct Options {
        std::string log, out, title = "training loss";
        bool log_y = false;
    };
    auto o = std::make_shared<Options>();
    app.add_option("--log", o->log, "Training log, JSON lines with step, train_loss, val_loss")->required();
    app.add_option("--out", o->out, "PNG to write")->required();
    app.add_option("--title", o->title, "Title")->capture_default_str();
    app.add_flag("--log-y", o->log_y, "Logarithmic loss axis");
    return [o]() {
        std::string text = read_file(o->log);
        io::LineSeries train{"train (EMA)", {}, {}, {31, 119, 180}}, val{"validation", {}, {}, {214, 39, 40}};
        long line_no = 0;
        size_t pos   = 0;
        while (pos < text.size()) {
            size_t end = text.find('\n', pos);
            if (end == std::string::npos) end = text.size();
            std::string line = text.substr(pos, end - pos);
            pos              = end + 1;
            ++line_no;
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            nlohmann::json j;
            try {
                j = nlohmann::json::parse(line);
            } catch (const nlohmann::json::exception& e) {
                PF_FAIL_INPUT((Where{o->log, line_no, ""}), "not a JSON object: {}", e.what());
            }
            PF_EXPECT_INPUT(j.is_object() && j.contains("step") && j["step"].is_number(),
                            (Where{o->log, line_no, "step"}), "each line needs a numeric \"step\"");
            const double step = j["step"].get<double>();
            auto value        = [&](const char* key) {
                return j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                                                    : std::numeric_limits<double>::quiet_NaN();
            };
            train.x.push_back(step);
            train.y.push_back(value("train_loss"));
            val.x.push_back(step);
            val.y.push_back(value("val_loss"));
        }
        io::write_line_plot(o->out, {train, val}, o->title, "step", "loss", o->log_y);
        log::info("plot-loss", "{}: {} points", o->out, train.x.size());
        return 0;
    };
}

}  // namespace phasefusion::cli
