#include "eval/guo_evaluator.h"

#include <torch/torch.h>

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "core/error.h"
#include "io/bundle_file.h"

namespace phasefusion::eval {
namespace nn = torch::nn;
namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Config

namespace {

template <typename Fn>
void visit_fields(GuoEvaluatorConfig& c, Fn&& fn) {
    fn("dim_pose", c.dim_pose);
    fn("dim_word", c.dim_word);
    fn("dim_pos_ohot", c.dim_pos_ohot);
    fn("dim_text_hidden", c.dim_text_hidden);
    fn("dim_motion_hidden", c.dim_motion_hidden);
    fn("dim_coemb_hidden", c.dim_coemb_hidden);
    fn("dim_movement_enc_hidden", c.dim_movement_enc_hidden);
    fn("dim_movement_latent", c.dim_movement_latent);
    fn("unit_length", c.unit_length);
    fn("max_text_len", c.max_text_len);
    fn("max_motion_length", c.max_motion_length);
}

}  // namespace

void GuoEvaluatorConfig::validate(const std::string& source) const {
    GuoEvaluatorConfig copy = *this;
    visit_fields(copy, [&](const char* key, int& v) {
        PF_EXPECT_INPUT(v >= 1 && v <= 65536, (Where{source, 0, key}), "must be in [1, 65536], got {}", v);
    });
    PF_EXPECT_INPUT(dim_pose > 4, (Where{source, 0, "dim_pose"}),
                    "must exceed 4 (the 4 foot-contact columns are dropped), got {}", dim_pose);
    PF_EXPECT_INPUT(dim_pos_ohot == kGuoPOSCount, (Where{source, 0, "dim_pos_ohot"}),
                    "must be {} (the reference's POS categories), got {}", kGuoPOSCount, dim_pos_ohot);
    PF_EXPECT_INPUT(unit_length == 4, (Where{source, 0, "unit_length"}),
                    "must be 4 (the movement encoder's two stride-2 convolutions), got {}", unit_length);
    PF_EXPECT_INPUT(max_motion_length >= unit_length, (Where{source, 0, "max_motion_length"}),
                    "must be at least unit_length {}, got {}", unit_length, max_motion_length);
}

std::string GuoEvaluatorConfig::to_json() const {
    json j                  = json::object();
    GuoEvaluatorConfig copy = *this;
    visit_fields(copy, [&](const char* key, int& v) { j[key] = v; });
    return j.dump();
}

GuoEvaluatorConfig GuoEvaluatorConfig::from_json(const std::string& text, const std::string& source) {
    json j = parse_config_object(text, source);
    GuoEvaluatorConfig c;
    read_config_fields(
        j, c, [](auto& config, auto&& fn) { visit_fields(config, fn); }, {}, source);
    c.validate(source);
    return c;
}

// ---------------------------------------------------------------------------------------------
// POS

namespace {

constexpr std::array<std::string_view, 9> kPOSNames = {"VERB", "NOUN", "DET", "ADP", "NUM",
                                                       "AUX",  "PRON", "ADJ", "ADV"};
// text-to-motion utils/word_vectorizer.py VIP_dict, checked in this order.
const std::vector<std::pair<GuoPOS, std::vector<std::string_view>>>& vip_lists() {
    static const std::vector<std::pair<GuoPOS, std::vector<std::string_view>>> lists = {
        {GuoPOS::LocVIP,
         {"left", "right", "clockwise", "counterclockwise", "anticlockwise", "forward", "back", "backward",
          "up", "down", "straight", "curve"}},
        {GuoPOS::BodyVIP,
         {"arm", "chin", "foot", "feet", "face", "hand", "mouth", "leg", "waist", "eye", "knee", "shoulder",
          "thigh"}},
        {GuoPOS::ObjVIP,
         {"stair", "dumbbell", "chair", "window", "floor", "car", "ball", "handrail", "baseball",
          "basketball"}},
        {GuoPOS::ActVIP,
         {"walk",  "run",   "swing",   "pick",  "bring",   "kick",   "put",    "squat", "throw",
          "hop",   "dance", "jump",    "turn",  "stumble", "dance",  "stop",   "sit",   "lift",
          "lower", "raise", "wash",    "stand", "kneel",   "stroll", "rub",    "bend",  "balance",
          "flap",  "jog",   "shuffle", "lean",  "rotate",  "spin",   "spread", "climb"}},
        {GuoPOS::DescVIP,
         {"slowly", "carefully", "fast", "careful", "slow", "quickly", "happy", "angry", "sad", "happily",
          "angrily", "sadly"}},
    };
    return lists;
}

}  // namespace

GuoPOS guo_pos_category(std::string_view word, std::string_view pos) {
    for (const auto& [category, words] : vip_lists())
        if (std::find(words.begin(), words.end(), word) != words.end()) return category;
    for (size_t i = 0; i < kPOSNames.size(); ++i)
        if (kPOSNames[i] == pos) return static_cast<GuoPOS>(i);
    return GuoPOS::OTHER;
}

std::pair<std::string, std::string> split_tagged_token(std::string_view token) {
    const auto slash = token.rfind('/');
    if (slash == std::string_view::npos) return {std::string(token), "OTHER"};
    return {std::string(token.substr(0, slash)), std::string(token.substr(slash + 1))};
}

// ---------------------------------------------------------------------------------------------
// Modules

namespace {

// The reference's init_weight: xavier-normal weights and zero biases of Conv1d, ConvTranspose1d
// and Linear.
void init_weight(nn::Module& m) {
    torch::NoGradGuard no_grad;
    // Recursion by hand: Module::modules() needs shared_from_this, unavailable in a constructor.
    if (dynamic_cast<nn::LinearImpl*>(&m) || dynamic_cast<nn::Conv1dImpl*>(&m) ||
        dynamic_cast<nn::ConvTranspose1dImpl*>(&m)) {
        for (auto& p : m.named_parameters(/*recurse=*/false)) {
            if (p.key() == "weight") nn::init::xavier_normal_(p.value());
            if (p.key() == "bias") p.value().zero_();
        }
    }
    for (const auto& child : m.children()) init_weight(*child);
}

nn::LeakyReLU leaky() {
    return nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2));
}

nn::Sequential make_output_net(int hidden, int out) {
    return nn::Sequential(nn::Linear(2 * hidden, hidden),
                          nn::LayerNorm(nn::LayerNormOptions({hidden}).eps(1e-5)), leaky(),
                          nn::Linear(hidden, out));
}

nn::GRU bigru(int hidden) {
    return nn::GRU(nn::GRUOptions(hidden, hidden).batch_first(true).bidirectional(true));
}

// BiGRU over the embedded inputs [B, L, H] with lengths [B]; -> cat(h_fwd, h_bwd) [B, 2H] in
// input order (pack_padded_sequence sorts and unsorts).
torch::Tensor bigru_last(nn::GRU& gru, const torch::Tensor& hidden, const torch::Tensor& x,
                         const torch::Tensor& lengths) {
    const int64_t B = x.size(0);
    auto packed     = nn::utils::rnn::pack_padded_sequence(x, lengths.to(torch::kCPU).to(torch::kLong),
                                                           /*batch_first=*/true, /*enforce_sorted=*/false);
    auto result     = gru->forward_with_packed_input(packed, hidden.repeat({1, B, 1}).contiguous());
    auto h_n        = std::get<1>(result);  // [2, B, H]
    return torch::cat({h_n[0], h_n[1]}, -1);
}

}  // namespace

MovementConvEncoderImpl::MovementConvEncoderImpl(int input_size, int hidden_size, int output_size) {
    main = register_module(
        "main",
        nn::Sequential(nn::Conv1d(nn::Conv1dOptions(input_size, hidden_size, 4).stride(2).padding(1)),
                       nn::Dropout(0.2), leaky(),
                       nn::Conv1d(nn::Conv1dOptions(hidden_size, output_size, 4).stride(2).padding(1)),
                       nn::Dropout(0.2), leaky()));
    out_net = register_module("out_net", nn::Linear(output_size, output_size));
    init_weight(*this);
}

torch::Tensor MovementConvEncoderImpl::forward(const torch::Tensor& x) {
    auto h = main->forward(x.permute({0, 2, 1})).permute({0, 2, 1});  // [B, T / 4, latent]
    return out_net->forward(h);
}

MovementConvDecoderImpl::MovementConvDecoderImpl(int input_size, int hidden_size, int output_size) {
    main = register_module(
        "main",
        nn::Sequential(
            nn::ConvTranspose1d(nn::ConvTranspose1dOptions(input_size, hidden_size, 4).stride(2).padding(1)),
            leaky(),
            nn::ConvTranspose1d(nn::ConvTranspose1dOptions(hidden_size, output_size, 4).stride(2).padding(1)),
            leaky()));
    out_net = register_module("out_net", nn::Linear(output_size, output_size));
    init_weight(*this);
}

torch::Tensor MovementConvDecoderImpl::forward(const torch::Tensor& z) {
    auto h = main->forward(z.permute({0, 2, 1})).permute({0, 2, 1});  // [B, T, out]
    return out_net->forward(h);
}

BiGRUCoImpl::BiGRUCoImpl(int input_size, int hidden_size, int output_size) {
    hidden     = register_parameter("hidden", torch::randn({2, 1, hidden_size}));
    input_emb  = register_module("input_emb", nn::Linear(input_size, hidden_size));
    gru        = register_module("gru", bigru(hidden_size));
    output_net = register_module("output_net", make_output_net(hidden_size, output_size));
    init_weight(*input_emb);
    init_weight(*output_net);
}

torch::Tensor BiGRUCoImpl::forward(const torch::Tensor& x, const torch::Tensor& lengths) {
    return output_net->forward(bigru_last(gru, hidden, input_emb->forward(x), lengths));  // [B, out]
}

TextEncoderBiGRUCoImpl::TextEncoderBiGRUCoImpl(int word_size, int pos_size, int hidden_size,
                                               int output_size) {
    hidden     = register_parameter("hidden", torch::randn({2, 1, hidden_size}));
    pos_emb    = register_module("pos_emb", nn::Linear(pos_size, word_size));
    input_emb  = register_module("input_emb", nn::Linear(word_size, hidden_size));
    gru        = register_module("gru", bigru(hidden_size));
    output_net = register_module("output_net", make_output_net(hidden_size, output_size));
    init_weight(*input_emb);
    init_weight(*pos_emb);
    init_weight(*output_net);
}

torch::Tensor TextEncoderBiGRUCoImpl::forward(const torch::Tensor& words, const torch::Tensor& pos,
                                              const torch::Tensor& lengths) {
    auto x = input_emb->forward(words + pos_emb->forward(pos));  // [B, L, H]
    return output_net->forward(bigru_last(gru, hidden, x, lengths));
}

// ---------------------------------------------------------------------------------------------
// GuoEvaluator

struct GuoEvaluator::State {
    GuoEvaluatorConfig config;
    std::vector<std::string> vocabulary;
    std::unordered_map<std::string, int64_t> row;
    torch::Tensor word_vectors;  // [V, dim_word]
    std::vector<float> mean, std;
    std::string source, extra_json = "{}";
    TextEncoderBiGRUCo text{nullptr};
    MotionEncoderBiGRUCo motion{nullptr};
    MovementConvEncoder movement{nullptr};
};

GuoEvaluator::GuoEvaluator() : s_(std::make_shared<State>()) {}

GuoEvaluator GuoEvaluator::create(const GuoEvaluatorConfig& c, std::vector<std::string> vocabulary,
                                  torch::Tensor word_vectors, std::vector<float> mean, std::vector<float> std,
                                  uint64_t seed) {
    c.validate();
    GuoEvaluator e;
    State& s = *e.s_;
    s.config = c;
    for (const char* w : {"unk", "sos", "eos"})
        PF_EXPECT_INPUT(std::find(vocabulary.begin(), vocabulary.end(), w) != vocabulary.end(),
                        (Where{"vocabulary", 0, w}), "the vocabulary needs the word '{}'", w);
    for (size_t i = 0; i < vocabulary.size(); ++i) s.row.emplace(vocabulary[i], static_cast<int64_t>(i));
    PF_EXPECT_INPUT(s.row.size() == vocabulary.size(), (Where{"vocabulary", 0, ""}),
                    "the vocabulary has repeated words");
    s.vocabulary    = std::move(vocabulary);
    const int64_t V = static_cast<int64_t>(s.vocabulary.size());
    auto gen        = at::detail::createCPUGenerator(seed);
    if (word_vectors.defined()) {
        PF_CHECK(word_vectors.dim() == 2 && word_vectors.size(0) == V && word_vectors.size(1) == c.dim_word,
                 "word vectors must be [{}, {}]", V, c.dim_word);
        s.word_vectors = word_vectors.to(torch::kFloat).contiguous().clone();
    } else {
        s.word_vectors = at::randn({V, c.dim_word}, gen, torch::TensorOptions().dtype(torch::kFloat));
    }
    if (mean.empty()) mean.assign(c.dim_pose, 0.f);
    if (std.empty()) std.assign(c.dim_pose, 1.f);
    PF_CHECK(static_cast<int>(mean.size()) == c.dim_pose && static_cast<int>(std.size()) == c.dim_pose,
             "mean/std must have dim_pose {} values", c.dim_pose);
    s.mean = std::move(mean);
    s.std  = std::move(std);
    torch::manual_seed(seed);
    s.movement = MovementConvEncoder(c.dim_pose - 4, c.dim_movement_enc_hidden, c.dim_movement_latent);
    s.text     = TextEncoderBiGRUCo(c.dim_word, c.dim_pos_ohot, c.dim_text_hidden, c.dim_coemb_hidden);
    s.motion   = MotionEncoderBiGRUCo(c.dim_movement_latent, c.dim_motion_hidden, c.dim_coemb_hidden);
    s.movement->eval();
    s.text->eval();
    s.motion->eval();
    return e;
}

std::vector<std::pair<std::string, torch::Tensor>> GuoEvaluator::named_tensors() const {
    std::vector<std::pair<std::string, torch::Tensor>> out;
    auto add = [&](const std::string& prefix, const nn::Module& m) {
        for (const auto& p : m.named_parameters()) out.emplace_back(prefix + p.key(), p.value());
        for (const auto& p : m.named_buffers()) out.emplace_back(prefix + p.key(), p.value());
    };
    add("text_encoder.", *s_->text);
    add("motion_encoder.", *s_->motion);
    add("movement_encoder.", *s_->movement);
    out.emplace_back("word_vectors", s_->word_vectors);
    out.emplace_back("mean", torch::tensor(s_->mean));
    out.emplace_back("std", torch::tensor(s_->std));
    return out;
}

namespace {

void add_f32_tensor(io::BundleWriter& w, const std::string& name, const torch::Tensor& t) {
    auto c = t.detach().to(torch::kCPU).to(torch::kFloat).contiguous();
    w.add_f32(name, c.sizes().vec(),
              std::span<const float>(c.data_ptr<float>(), static_cast<size_t>(c.numel())));
}

void read_f32_tensor(const io::BundleReader& r, const std::string& name, torch::Tensor& dst) {
    auto v = r.f32(name, dst.sizes().vec());
    torch::NoGradGuard no_grad;
    dst.copy_(torch::from_blob(v.data(), dst.sizes(), torch::kFloat));
}

}  // namespace

void GuoEvaluator::save(const fs::path& file) const {
    save(file, "{}", {});
}

void GuoEvaluator::save(const fs::path& file, const std::string& extra_json,
                        const std::vector<std::pair<std::string, torch::Tensor>>& extra_tensors) const {
    json j           = json::parse(s_->extra_json);
    const json extra = json::parse(extra_json);
    for (const auto& [k, v] : extra.items()) j[k] = v;
    j["kind"]           = "guo_evaluator";
    j["format_version"] = 1;
    j["config"]         = json::parse(s_->config.to_json());
    j["vocabulary"]     = s_->vocabulary;
    j["source"]         = s_->source;
    io::BundleWriter w;
    w.set_json(j.dump());
    for (const auto& [name, t] : named_tensors()) add_f32_tensor(w, name, t);
    for (const auto& [name, t] : extra_tensors) add_f32_tensor(w, name, t);
    w.write(file);
}

GuoEvaluator GuoEvaluator::load(const fs::path& file) {
    const io::BundleReader r = io::BundleReader::open(file);
    const std::string path   = file.string();
    json j;
    try {
        j = json::parse(r.json());
    } catch (const json::exception& e) {
        PF_FAIL_INPUT((Where{path, 0, "header"}), "bad JSON document: {}", e.what());
    }
    PF_EXPECT_INPUT(j.is_object() && j.value("kind", "") == "guo_evaluator", (Where{path, 0, "kind"}),
                    "not an evaluator file (kind must be \"guo_evaluator\")");
    PF_EXPECT_INPUT(j.contains("format_version") && j["format_version"].is_number_integer() &&
                        j["format_version"].get<int>() == 1,
                    (Where{path, 0, "format_version"}),
                    "unsupported evaluator format_version (this build reads 1)");
    PF_EXPECT_INPUT(j.contains("config"), (Where{path, 0, "config"}), "the evaluator file has no config");
    const auto config = GuoEvaluatorConfig::from_json(j["config"].dump(), path + ": config");
    PF_EXPECT_INPUT(j.contains("vocabulary") && j["vocabulary"].is_array(), (Where{path, 0, "vocabulary"}),
                    "the evaluator file has no vocabulary array");
    std::vector<std::string> vocabulary;
    for (const auto& w : j["vocabulary"]) {
        PF_EXPECT_INPUT(w.is_string(), (Where{path, 0, "vocabulary"}), "vocabulary entries must be strings");
        vocabulary.push_back(w.get<std::string>());
    }
    const int64_t V = static_cast<int64_t>(vocabulary.size());
    auto mean       = r.f32("mean", {config.dim_pose});
    auto std        = r.f32("std", {config.dim_pose});
    auto wv         = r.f32("word_vectors", {V, config.dim_word});
    GuoEvaluator e;
    try {
        e = create(config, std::move(vocabulary),
                   torch::from_blob(wv.data(), {V, config.dim_word}, torch::kFloat).clone(), std::move(mean),
                   std::move(std), 0);
    } catch (Error& err) {
        err.add_context("loading evaluator " + path);
        throw;
    }
    auto load_module = [&](const std::string& prefix, nn::Module& m) {
        for (auto& p : m.named_parameters()) read_f32_tensor(r, prefix + p.key(), p.value());
        for (auto& p : m.named_buffers()) read_f32_tensor(r, prefix + p.key(), p.value());
    };
    load_module("text_encoder.", *e.s_->text);
    load_module("motion_encoder.", *e.s_->motion);
    load_module("movement_encoder.", *e.s_->movement);
    e.s_->source = j.value("source", "");
    json extra   = j;
    for (const char* k : {"kind", "format_version", "config", "vocabulary", "source"}) extra.erase(k);
    e.s_->extra_json = extra.dump();
    return e;
}

const GuoEvaluatorConfig& GuoEvaluator::config() const {
    return s_->config;
}
const std::vector<std::string>& GuoEvaluator::vocabulary() const {
    return s_->vocabulary;
}
const torch::Tensor& GuoEvaluator::word_vectors() const {
    return s_->word_vectors;
}
const std::vector<float>& GuoEvaluator::mean() const {
    return s_->mean;
}
const std::vector<float>& GuoEvaluator::std() const {
    return s_->std;
}
const std::string& GuoEvaluator::source() const {
    return s_->source;
}
void GuoEvaluator::set_source(std::string source) {
    s_->source = std::move(source);
}
const std::string& GuoEvaluator::extra_json() const {
    return s_->extra_json;
}
void GuoEvaluator::set_extra_json(std::string json_object) {
    s_->extra_json = std::move(json_object);
}
TextEncoderBiGRUCo& GuoEvaluator::text_encoder() {
    return s_->text;
}
MotionEncoderBiGRUCo& GuoEvaluator::motion_encoder() {
    return s_->motion;
}
MovementConvEncoder& GuoEvaluator::movement_encoder() {
    return s_->movement;
}
const TextEncoderBiGRUCo& GuoEvaluator::text_encoder() const {
    return s_->text;
}
const MotionEncoderBiGRUCo& GuoEvaluator::motion_encoder() const {
    return s_->motion;
}
const MovementConvEncoder& GuoEvaluator::movement_encoder() const {
    return s_->movement;
}

void GuoEvaluator::copy_weights_from(const GuoEvaluator& other) {
    torch::NoGradGuard no_grad;
    auto copy = [](nn::Module& dst, const nn::Module& src) {
        auto a = dst.named_parameters(), b = src.named_parameters();
        PF_CHECK(a.size() == b.size(), "modules differ");
        for (auto& p : a) p.value().copy_(b[p.key()]);
    };
    copy(*s_->text, *other.s_->text);
    copy(*s_->motion, *other.s_->motion);
    copy(*s_->movement, *other.s_->movement);
}

GuoTextInput GuoEvaluator::text_input(std::string_view caption) const {
    const auto& c                   = s_->config;
    std::vector<std::string> tokens = {"sos/OTHER"};
    size_t pos                      = 0;
    int n_words                     = 0;
    while (pos < caption.size()) {
        while (pos < caption.size() &&
               (caption[pos] == ' ' || caption[pos] == '\t' || caption[pos] == '\n' || caption[pos] == '\r'))
            ++pos;
        size_t end = pos;
        while (end < caption.size() && caption[end] != ' ' && caption[end] != '\t' && caption[end] != '\n' &&
               caption[end] != '\r')
            ++end;
        if (end > pos && n_words < c.max_text_len) {
            tokens.emplace_back(caption.substr(pos, end - pos));
            ++n_words;
        }
        pos = end;
    }
    tokens.emplace_back("eos/OTHER");
    const int64_t L = static_cast<int64_t>(tokens.size());
    std::vector<int64_t> rows;
    GuoTextInput in;
    in.pos = torch::zeros({L, c.dim_pos_ohot});
    for (int64_t i = 0; i < L; ++i) {
        auto [word, tag] = split_tagged_token(tokens[static_cast<size_t>(i)]);
        auto it          = s_->row.find(word);
        GuoPOS category  = GuoPOS::OTHER;
        if (it == s_->row.end()) {
            rows.push_back(s_->row.at("unk"));
        } else {
            rows.push_back(it->second);
            category = guo_pos_category(word, tag);
        }
        in.pos_index.push_back(static_cast<int>(category));
        in.pos[i][static_cast<int>(category)] = 1.0f;
    }
    in.words = s_->word_vectors.index_select(0, torch::tensor(rows, torch::kLong));  // [L, dim_word]
    return in;
}

GuoEvaluator::TextBatch GuoEvaluator::text_batch(const std::vector<std::string>& captions) const {
    const auto& c   = s_->config;
    const int64_t B = static_cast<int64_t>(captions.size());
    std::vector<GuoTextInput> inputs;
    int64_t L = 1;
    for (const auto& cap : captions) {
        inputs.push_back(text_input(cap));
        L = std::max(L, inputs.back().words.size(0));
    }
    TextBatch b;
    b.words = torch::zeros({B, L, c.dim_word});
    b.pos   = torch::zeros({B, L, c.dim_pos_ohot});
    std::vector<int64_t> lengths;
    for (int64_t i = 0; i < B; ++i) {
        const auto& in  = inputs[static_cast<size_t>(i)];
        const int64_t n = in.words.size(0);
        b.words[i].slice(0, 0, n).copy_(in.words);
        b.pos[i].slice(0, 0, n).copy_(in.pos);
        lengths.push_back(n);
    }
    b.lengths = torch::tensor(lengths, torch::kLong);  // [B]
    return b;
}

torch::Tensor GuoEvaluator::embed_text(const std::vector<std::string>& captions) const {
    const auto& c = s_->config;
    if (captions.empty()) return torch::zeros({0, c.dim_coemb_hidden});
    torch::NoGradGuard no_grad;
    s_->text->eval();
    auto b = text_batch(captions);
    return s_->text->forward(b.words, b.pos, b.lengths);  // [B, dim_coemb_hidden]
}

GuoMotionInput GuoEvaluator::motion_input(const std::vector<motion::FeatureFrames>& features) const {
    const auto& c   = s_->config;
    const int64_t B = static_cast<int64_t>(features.size());
    const int D = c.dim_pose, Din = c.dim_pose - 4;
    GuoMotionInput in;
    in.motions = torch::zeros({B, c.max_motion_length, Din});
    std::vector<int64_t> lengths;
    auto acc = in.motions.accessor<float, 3>();
    for (int64_t b = 0; b < B; ++b) {
        const auto& f = features[static_cast<size_t>(b)];
        PF_EXPECT_INPUT(f.dim == D, (Where{"motion " + std::to_string(b), 0, "dim"}),
                        "features have {} dimensions, the evaluator reads {}", f.dim, D);
        int n = std::min(f.n_frames, c.max_motion_length);
        n     = n / c.unit_length * c.unit_length;
        PF_EXPECT_INPUT(n >= c.unit_length, (Where{"motion " + std::to_string(b), 0, "n_frames"}),
                        "{} frames; the evaluator needs at least {}", f.n_frames, c.unit_length);
        for (int t = 0; t < n; ++t) {
            const float* row = f.row(t);
            for (int k = 0; k < Din; ++k) acc[b][t][k] = (row[k] - s_->mean[k]) / s_->std[k];
        }
        lengths.push_back(n);
    }
    in.lengths = torch::tensor(lengths, torch::kLong);
    return in;
}

torch::Tensor GuoEvaluator::embed_normalised_motion(const torch::Tensor& motions,
                                                    const torch::Tensor& lengths) const {
    auto movements = s_->movement->forward(motions);  // [B, T / 4, latent]
    if (movements.requires_grad()) movements = movements.detach();
    return s_->motion->forward(movements, torch::div(lengths, s_->config.unit_length, "floor"));
}

torch::Tensor GuoEvaluator::embed_motion(const std::vector<motion::FeatureFrames>& features) const {
    const auto& c = s_->config;
    if (features.empty()) return torch::zeros({0, c.dim_coemb_hidden});
    torch::NoGradGuard no_grad;
    s_->movement->eval();
    s_->motion->eval();
    auto in = motion_input(features);
    return embed_normalised_motion(in.motions, in.lengths);  // [B, dim_coemb_hidden]
}

}  // namespace phasefusion::eval
