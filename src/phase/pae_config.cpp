#include "phase/pae_config.h"

#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"

namespace phasefusion::phase {
namespace {

using nlohmann::json;

// One table of fields drives both directions, so a new field cannot be forgotten in one of them.
template <typename Fn>
void visit_fields(PAEConfig& c, Fn&& fn) {
    fn("n_phases", c.n_phases);
    fn("max_frequency", c.max_frequency);
    fn("sin_only", c.sin_only);
    fn("encoder_frames", c.encoder_frames);
    fn("encoder_channels", c.encoder_channels);
    fn("encoder_hidden", c.encoder_hidden);
    fn("encoder_dropout", c.encoder_dropout);
    fn("decoder_channels", c.decoder_channels);
    fn("decoder_kernel", c.decoder_kernel);
    fn("deepphase_phases", c.deepphase_phases);
    fn("deepphase_kernel", c.deepphase_kernel);
    fn("window_frames", c.window_frames);
    fn("window_stride", c.window_stride);
    fn("min_frames", c.min_frames);
    fn("mirror", c.mirror);
    fn("fps", c.fps);
    fn("lambda_local", c.lambda_local);
    fn("lambda_global", c.lambda_global);
    fn("batch_size", c.batch_size);
    fn("lr_max", c.lr_max);
    fn("lr_min", c.lr_min);
    fn("steps", c.steps);
    fn("time_budget_s", c.time_budget_s);
    fn("validate_every", c.validate_every);
    fn("checkpoint_every", c.checkpoint_every);
    fn("seed", c.seed);
    fn("threads", c.threads);
    fn("segments.lambda1", c.segments.lambda1);
    fn("segments.lambda2", c.segments.lambda2);
    fn("segments.lambda3", c.segments.lambda3);
    fn("segments.min_length", c.segments.min_length);
    fn("segments.pool_size", c.segments.pool_size);
    fn("segments.min_separation", c.segments.min_separation);
}

}  // namespace

void PAEConfig::validate() const {
    auto bad = [](const char* field, const std::string& why) {
        throw Error(ErrorKind::BadInput, Where{"", 0, std::string("config.") + field}, why);
    };
    if (n_phases < 1 || n_phases > 4096) bad("n_phases", "must be in [1, 4096]");
    if (max_frequency < 1 || max_frequency > 1000) bad("max_frequency", "must be in [1, 1000]");
    if (encoder_frames < 4 || encoder_frames > 1024) bad("encoder_frames", "must be in [4, 1024]");
    if (encoder_channels < 1 || encoder_hidden < 1 || decoder_channels < 1)
        bad("encoder_channels", "must be >= 1");
    if (!(encoder_dropout >= 0 && encoder_dropout < 1)) bad("encoder_dropout", "must be in [0, 1)");
    if (decoder_kernel < 1 || decoder_kernel % 2 == 0) bad("decoder_kernel", "must be odd and >= 1");
    if (deepphase_kernel < 1 || deepphase_kernel % 2 == 0) bad("deepphase_kernel", "must be odd and >= 1");
    if (deepphase_phases < 1) bad("deepphase_phases", "must be >= 1");
    if (window_frames < 8) bad("window_frames", "must be >= 8");
    if (window_stride < 1) bad("window_stride", "must be >= 1");
    if (min_frames < 4 || min_frames > window_frames) bad("min_frames", "must be in [4, window_frames]");
    if (!(fps > 0)) bad("fps", "must be > 0");
    if (lambda_local < 0 || lambda_global < 0) bad("lambda_local", "loss weights must be >= 0");
    if (batch_size < 1 || batch_size > 4096) bad("batch_size", "must be in [1, 4096]");
    if (!(lr_max > 0) || !(lr_min >= 0) || lr_min > lr_max)
        bad("lr_max", "need 0 <= lr_min <= lr_max, lr_max > 0");
    if (steps < 1) bad("steps", "must be >= 1");
    if (time_budget_s < 0) bad("time_budget_s", "must be >= 0");
    if (validate_every < 1 || checkpoint_every < 1) bad("validate_every", "must be >= 1");
    segments.validate();
}

std::string PAEConfig::to_json() const {
    json j;
    PAEConfig copy = *this;
    j["kind"]      = kind == PAEKind::Periodic ? "periodic" : "deepphase";
    visit_fields(copy, [&](const char* key, auto& value) { j[key] = value; });
    return j.dump(1);
}

PAEConfig PAEConfig::from_json(const std::string& text, const std::string& source) {
    const json j = parse_config_object(text, source);
    PAEConfig c;
    read_config_fields(
        j, c, [](auto& config, auto&& fn) { visit_fields(config, fn); }, {"kind"}, source);
    if (j.contains("kind")) {
        std::string kind = j["kind"].is_string() ? j["kind"].get<std::string>() : "";
        PF_EXPECT_INPUT(kind == "periodic" || kind == "deepphase", (Where{source, 0, "kind"}),
                        "expected \"periodic\" or \"deepphase\"");
        c.kind = kind == "periodic" ? PAEKind::Periodic : PAEKind::DeepPhase;
    }
    c.validate();
    return c;
}

}  // namespace phasefusion::phase
