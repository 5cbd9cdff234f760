#include "diffusion/diffusion_config.h"

#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"

namespace phasefusion::diffusion {
namespace {

using nlohmann::json;

// One table of fields drives both directions, so a new field cannot be forgotten in one of them.
template <typename Fn>
void visit_fields(DiffusionConfig& c, Fn&& fn) {
    fn("diffusion_steps", c.diffusion_steps);
    fn("d_model", c.d_model);
    fn("n_layers", c.n_layers);
    fn("n_heads", c.n_heads);
    fn("ff_dim", c.ff_dim);
    fn("dropout", c.dropout);
    fn("text_encoder", c.text_encoder);
    fn("text_dim", c.text_dim);
    fn("text_layers", c.text_layers);
    fn("text_heads", c.text_heads);
    fn("text_ff_dim", c.text_ff_dim);
    fn("text_max_tokens", c.text_max_tokens);
    fn("text_min_count", c.text_min_count);
    fn("text_word_dim", c.text_word_dim);
    fn("text_word_vectors", c.text_word_vectors);
    fn("text_vocab_top", c.text_vocab_top);
    fn("timing_head", c.timing_head);
    fn("lambda_timing", c.lambda_timing);
    fn("mirror", c.mirror);
    fn("p_drop_text", c.p_drop_text);
    fn("p_drop_pose", c.p_drop_pose);
    fn("lambda_motion", c.lambda_motion);
    fn("motion_rows", c.motion_rows);
    fn("batch_size", c.batch_size);
    fn("lr_max", c.lr_max);
    fn("lr_min", c.lr_min);
    fn("warmup_steps", c.warmup_steps);
    fn("steps", c.steps);
    fn("time_budget_s", c.time_budget_s);
    fn("validate_every", c.validate_every);
    fn("checkpoint_every", c.checkpoint_every);
    fn("seed", c.seed);
    fn("threads", c.threads);
}

}  // namespace

DiffusionConfig DiffusionConfig::paper() {
    DiffusionConfig c;
    c.d_model    = 512;
    c.n_layers   = 8;
    c.n_heads    = 4;
    c.ff_dim     = 1024;
    c.dropout    = 0.1;
    c.batch_size = 128;
    c.lr_max     = 1e-4;
    c.lr_min     = 1e-6;
    c.text_dim   = 512;
    return c;
}

void DiffusionConfig::validate() const {
    auto bad = [](const char* field, const std::string& why) {
        throw Error(ErrorKind::BadInput, Where{"", 0, std::string("config.") + field}, why);
    };
    if (diffusion_steps < 2 || diffusion_steps > 100000) bad("diffusion_steps", "must be in [2, 100000]");
    if (d_model < 8 || d_model > 8192) bad("d_model", "must be in [8, 8192]");
    if (n_heads < 1 || d_model % n_heads != 0) bad("n_heads", "must be >= 1 and divide d_model");
    if (n_layers < 1 || n_layers > 64) bad("n_layers", "must be in [1, 64]");
    if (ff_dim < 1) bad("ff_dim", "must be >= 1");
    if (!(dropout >= 0 && dropout < 1)) bad("dropout", "must be in [0, 1)");
    if (text_encoder != "builtin" && text_encoder != "clip") bad("text_encoder", "expected builtin or clip");
    if (text_dim < 8 || text_dim > 8192) bad("text_dim", "must be in [8, 8192]");
    if (text_heads < 1 || text_dim % text_heads != 0) bad("text_heads", "must be >= 1 and divide text_dim");
    if (text_layers < 1 || text_layers > 24) bad("text_layers", "must be in [1, 24]");
    if (text_ff_dim < 1) bad("text_ff_dim", "must be >= 1");
    if (text_max_tokens < 1 || text_max_tokens > 1024) bad("text_max_tokens", "must be in [1, 1024]");
    if (text_min_count < 1) bad("text_min_count", "must be >= 1");
    if (text_word_dim < 0 || text_word_dim > 4096) bad("text_word_dim", "must be in [0, 4096]");
    if (text_vocab_top < 0 || text_vocab_top > 1000000) bad("text_vocab_top", "must be in [0, 1000000]");
    if (!(lambda_timing >= 0)) bad("lambda_timing", "must be >= 0");
    if (!(p_drop_text >= 0 && p_drop_text <= 1)) bad("p_drop_text", "must be in [0, 1]");
    if (!(p_drop_pose >= 0 && p_drop_pose <= 1)) bad("p_drop_pose", "must be in [0, 1]");
    if (!(lambda_motion >= 0)) bad("lambda_motion", "must be >= 0");
    if (motion_rows < 0) bad("motion_rows", "must be >= 0");
    if (batch_size < 1 || batch_size > 4096) bad("batch_size", "must be in [1, 4096]");
    if (!(lr_max > 0) || !(lr_min >= 0) || lr_min > lr_max)
        bad("lr_max", "need 0 <= lr_min <= lr_max, lr_max > 0");
    if (warmup_steps < 0) bad("warmup_steps", "must be >= 0");
    if (steps < 1) bad("steps", "must be >= 1");
    if (!(time_budget_s >= 0)) bad("time_budget_s", "must be >= 0");
    if (validate_every < 1) bad("validate_every", "must be >= 1");
    if (checkpoint_every < 1) bad("checkpoint_every", "must be >= 1");
    if (threads < 0 || threads > 256) bad("threads", "must be in [0, 256]");
}

std::string DiffusionConfig::to_json() const {
    json j;
    DiffusionConfig copy = *this;
    j["schedule"]        = schedule == ScheduleKind::Cosine ? "cosine" : "linear";
    visit_fields(copy, [&](const char* key, auto& value) { j[key] = value; });
    return j.dump(1);
}

DiffusionConfig DiffusionConfig::from_json(const std::string& text, const std::string& source) {
    const json j = parse_config_object(text, source);
    DiffusionConfig c;
    read_config_fields(
        j, c, [](auto& config, auto&& fn) { visit_fields(config, fn); }, {"schedule"}, source);
    if (j.contains("schedule")) {
        std::string s = j["schedule"].is_string() ? j["schedule"].get<std::string>() : "";
        PF_EXPECT_INPUT(s == "cosine" || s == "linear", (Where{source, 0, "schedule"}),
                        "expected \"cosine\" or \"linear\"");
        c.schedule = s == "cosine" ? ScheduleKind::Cosine : ScheduleKind::Linear;
    }
    try {
        c.validate();
    } catch (Error& e) {
        throw e.set_file_if_empty(source);
    }
    return c;
}

}  // namespace phasefusion::diffusion
