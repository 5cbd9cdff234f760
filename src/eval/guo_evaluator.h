#pragma once

// The text-motion matching evaluator of Guo et al. 2022 ("Generating diverse and natural 3D human
// motions from text", CVPR 2022; EricGuo5513/text-to-motion networks/modules.py), the network
// behind R-precision, MM-Dist, FID and Diversity (text_motion_metrics.h). The modules, their
// registered names and shapes are exactly the reference's (golden README section 4), so an official
// checkpoint converted to the evaluator file below loads unchanged; train-evaluator trains our own.
//
// EVALUATOR FILE (io::BundleWriter, safetensors layout; a converter writes it from Python, so this
// layout is a contract):
//   JSON document {"kind": "guo_evaluator", "format_version": 1, "config": {GuoEvaluatorConfig},
//                  "vocabulary": ["unk", "sos", "eos", ...words...], "source": "free text"}
//     (other top-level keys are kept as extra JSON and otherwise ignored; train-evaluator adds
//     "training" and "quality")
//   tensors, all F32 (F16 is widened on load):
//     text_encoder.<name>      TextEncoderBiGRUCo's state_dict names: hidden, pos_emb.*, input_emb.*,
//                              gru.weight_ih_l0 ... gru.bias_hh_l0_reverse, output_net.{0,1,3}.*
//     motion_encoder.<name>    MotionEncoderBiGRUCo's: hidden, input_emb.*, gru.*, output_net.*
//     movement_encoder.<name>  MovementConvEncoder's: main.0.*, main.3.*, out_net.*
//     word_vectors             [V, dim_word], row i the vector of vocabulary[i]
//     mean, std                [dim_pose] the evaluator's own feature normalisation
//   Loading checks every entry's presence and shape against the config and names the first wrong
//   one; entries of other names (a trainer's checkpoint state) are ignored.

#include <torch/nn/module.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "eval/guo_evaluator_config.h"  // GuoEvaluatorConfig (torch-free, for the CLI)
#include "motion/feature_frames.h"

namespace phasefusion::eval {

// The 15 POS categories of the reference's POS_enumerator, in one-hot order.
enum class GuoPOS : int {
    VERB = 0,
    NOUN,
    DET,
    ADP,
    NUM,
    AUX,
    PRON,
    ADJ,
    ADV,
    LocVIP,
    BodyVIP,
    ObjVIP,
    ActVIP,
    DescVIP,
    OTHER
};
constexpr int kGuoPOSCount = 15;

// The category of a known word with spaCy tag `pos`: the first VIP list (Loc, Body, Obj, Act, Desc)
// holding the word, else the tag's category, else OTHER. (A word missing from the vocabulary is
// OTHER whatever its tag; GuoEvaluator applies that rule.)
GuoPOS guo_pos_category(std::string_view word, std::string_view pos);

// "walk/VERB" -> {"walk", "VERB"}; the last '/' splits; no '/': the whole token and "OTHER".
std::pair<std::string, std::string> split_tagged_token(std::string_view token);

// Conv1d(in, hidden, 4, 2, 1), Dropout(0.2), LeakyReLU(0.2), Conv1d(hidden, latent, 4, 2, 1),
// Dropout(0.2), LeakyReLU(0.2) as "main", then Linear(latent, latent) "out_net".
class MovementConvEncoderImpl : public torch::nn::Module {
  public:
    MovementConvEncoderImpl(int input_size, int hidden_size, int output_size);
    // [B, T, in] -> [B, T / 4, latent]
    torch::Tensor forward(const torch::Tensor& x);
    torch::nn::Sequential main{nullptr};
    torch::nn::Linear out_net{nullptr};
};
TORCH_MODULE(MovementConvEncoder);

// The autoencoder's other half (training only, not in the evaluator file): ConvTranspose1d(latent,
// hidden, 4, 2, 1), LeakyReLU(0.2), ConvTranspose1d(hidden, out, 4, 2, 1), LeakyReLU(0.2), then
// Linear(out, out). out = dim_pose (the reference reconstructs all features, contacts included).
class MovementConvDecoderImpl : public torch::nn::Module {
  public:
    MovementConvDecoderImpl(int input_size, int hidden_size, int output_size);
    // [B, T / 4, latent] -> [B, T, out]
    torch::Tensor forward(const torch::Tensor& z);
    torch::nn::Sequential main{nullptr};
    torch::nn::Linear out_net{nullptr};
};
TORCH_MODULE(MovementConvDecoder);

// The BiGRU co-embedding head both encoders share: learned initial state "hidden" [2, 1, H],
// "input_emb" Linear(in, H), "gru" bidirectional batch-first GRU(H, H), and "output_net" =
// [0 Linear(2H, H), 1 LayerNorm(H), 2 LeakyReLU(0.2), 3 Linear(H, out)] over cat(h_fwd, h_bwd).
class BiGRUCoImpl : public torch::nn::Module {
  public:
    BiGRUCoImpl(int input_size, int hidden_size, int output_size);
    // x [B, L, in] (padding beyond each length ignored), lengths [B] int64 >= 1, any order ->
    // [B, out] in input order.
    torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& lengths);
    torch::Tensor hidden;
    torch::nn::Linear input_emb{nullptr};
    torch::nn::GRU gru{nullptr};
    torch::nn::Sequential output_net{nullptr};
};
TORCH_MODULE(BiGRUCo);

// MotionEncoderBiGRUCo(input = latent, hidden = dim_motion_hidden, output = dim_coemb_hidden).
class MotionEncoderBiGRUCoImpl : public BiGRUCoImpl {
  public:
    using BiGRUCoImpl::BiGRUCoImpl;
};
TORCH_MODULE(MotionEncoderBiGRUCo);

// TextEncoderBiGRUCo: BiGRUCo over input_emb(word + pos_emb(pos_onehot)), with "pos_emb"
// Linear(dim_pos_ohot, dim_word) registered right after "hidden" (the reference's state_dict order).
class TextEncoderBiGRUCoImpl : public torch::nn::Module {
  public:
    TextEncoderBiGRUCoImpl(int word_size, int pos_size, int hidden_size, int output_size);
    // words [B, L, dim_word], pos [B, L, dim_pos_ohot], lengths [B] -> [B, out] in input order.
    torch::Tensor forward(const torch::Tensor& words, const torch::Tensor& pos, const torch::Tensor& lengths);
    torch::Tensor hidden;
    torch::nn::Linear pos_emb{nullptr}, input_emb{nullptr};
    torch::nn::GRU gru{nullptr};
    torch::nn::Sequential output_net{nullptr};
};
TORCH_MODULE(TextEncoderBiGRUCo);

// A caption as the encoder reads it: sos + the first max_text_len tokens + eos.
struct GuoTextInput {
    torch::Tensor words;         // [L, dim_word]
    torch::Tensor pos;           // [L, dim_pos_ohot] one-hot
    std::vector<int> pos_index;  // [L] the categories (tests, diagnostics)
};

// Motion as the encoders read it: normalised, contacts dropped, zero padded to max_motion_length.
struct GuoMotionInput {
    torch::Tensor motions;  // [B, max_motion_length, dim_pose - 4]
    torch::Tensor lengths;  // [B] int64 frames used, multiples of unit_length
};

class GuoEvaluator {
  public:
    // The evaluator file above; BadInput naming the entry on a wrong name or shape.
    static GuoEvaluator load(const std::filesystem::path& file);
    // Fresh modules with the reference's initialisation (xavier-normal weights, zero biases, randn
    // hidden) seeded by `seed`. vocabulary must hold "unk", "sos", "eos"; word_vectors [V, dim_word]
    // (undefined: seeded random rows); mean/std [dim_pose] (empty: 0 and 1).
    static GuoEvaluator create(const GuoEvaluatorConfig& config, std::vector<std::string> vocabulary,
                               torch::Tensor word_vectors, std::vector<float> mean, std::vector<float> std,
                               uint64_t seed);
    // Atomic. `extra_json` keys are added to the document; `extra_tensors` beside the weights
    // (checkpoints).
    void save(const std::filesystem::path& file) const;
    void save(const std::filesystem::path& file, const std::string& extra_json,
              const std::vector<std::pair<std::string, torch::Tensor>>& extra_tensors) const;

    // Captions as the dataset's tagged token strings ("a/DET person/NOUN walk/VERB forward/ADV"):
    // sos + first max_text_len tokens + eos, word vectors (unknown -> "unk"), POS one-hot (VIP lists
    // first, unknown tags -> OTHER, unknown words -> OTHER). -> [B, dim_coemb_hidden], input order.
    torch::Tensor embed_text(const std::vector<std::string>& tagged_captions) const;
    // Raw (de-normalised) dim_pose features of whole clips: normalised with the file's mean/std,
    // cut to max_motion_length and to a multiple of unit_length (floor; at least unit_length
    // frames), foot contacts dropped, movement encoder, BiGRU over len / unit_length steps.
    // -> [B, dim_coemb_hidden], input order (the reference sorts by length; we restore the order).
    torch::Tensor embed_motion(const std::vector<motion::FeatureFrames>& features) const;

    const GuoEvaluatorConfig& config() const;

    // The pieces of the two embeddings (the trainer, tests).
    GuoTextInput text_input(std::string_view tagged_caption) const;
    // Batched text inputs [B, L_max, .] zero padded, with lengths [B].
    struct TextBatch {
        torch::Tensor words, pos, lengths;
    };
    TextBatch text_batch(const std::vector<std::string>& tagged_captions) const;
    GuoMotionInput motion_input(const std::vector<motion::FeatureFrames>& features) const;
    // Normalised features without contacts [B, T, dim_pose - 4] (T a multiple of 4, zero padded
    // beyond each length), lengths [B] frames -> [B, dim_coemb_hidden], in the modules' current
    // train/eval mode; the movement features are detached (frozen, as the reference trains).
    torch::Tensor embed_normalised_motion(const torch::Tensor& motions, const torch::Tensor& lengths) const;

    const std::vector<std::string>& vocabulary() const;
    const torch::Tensor& word_vectors() const;  // [V, dim_word]
    const std::vector<float>& mean() const;
    const std::vector<float>& std() const;
    const std::string& source() const;
    void set_source(std::string source);
    const std::string& extra_json() const;  // other top-level keys of the loaded document, "{}" if none
    void set_extra_json(std::string json_object);  // what save() writes besides the required keys

    TextEncoderBiGRUCo& text_encoder();
    MotionEncoderBiGRUCo& motion_encoder();
    MovementConvEncoder& movement_encoder();
    const TextEncoderBiGRUCo& text_encoder() const;
    const MotionEncoderBiGRUCo& motion_encoder() const;
    const MovementConvEncoder& movement_encoder() const;
    // Every file tensor name ("text_encoder.gru.weight_ih_l0", "word_vectors", ...) -> the tensor,
    // in file order.
    std::vector<std::pair<std::string, torch::Tensor>> named_tensors() const;

    // Copies the three encoders' weights of another evaluator of the same config.
    void copy_weights_from(const GuoEvaluator& other);

  private:
    struct State;
    GuoEvaluator();
    std::shared_ptr<State> s_;
};

}  // namespace phasefusion::eval
