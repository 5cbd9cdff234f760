#include "generation_fixture.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace phasefusion::test {

namespace fs = std::filesystem;

fs::path tiny_word_vectors(const TempDir& dir) {
    const std::string text = R"({"precision":8,"dimensions":4,"size":7,"words":[],"vectors":{
        "a":[0.1,0.0,0.2,0.0,0.3,0],"person":[0.5,0.1,0.0,0.2,0.6,1],"walks":[1.0,0.9,0.0,0.1,1.4,2],
        "ambles":[0.95,0.92,0.05,0.1,1.3,3],"runs":[0.0,0.1,1.0,0.9,1.4,4],"the":[0.2,0.2,0.2,0.2,0.4,5],
        "jogs":[0.05,0.1,0.95,0.9,1.3,6]},"unkVector":[0,0,0,0]})";
    write_file_atomic(dir / "vectors.json", text);
    return dir / "vectors.json";
}

fs::path tiny_generation_config(const TempDir& dir) {
    const nlohmann::json c = {
        {"d_model", 32},          {"n_layers", 1},
        {"n_heads", 2},           {"ff_dim", 64},
        {"text_dim", 16},         {"text_layers", 1},
        {"text_heads", 2},        {"text_ff_dim", 32},
        {"diffusion_steps", 100}, {"batch_size", 4},
        {"motion_rows", 2},       {"steps", 12},
        {"warmup_steps", 2},      {"checkpoint_every", 50},
        {"validate_every", 6},    {"threads", 1},
        {"text_word_dim", 4},     {"text_word_vectors", tiny_word_vectors(dir).string()},
        {"text_vocab_top", 3},    {"timing_head", true},
        {"mirror", true}};
    write_file_atomic(dir / "gen.json", c.dump());
    return dir / "gen.json";
}

}  // namespace phasefusion::test
