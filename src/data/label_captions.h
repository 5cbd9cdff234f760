#pragma once

#include <string>
#include <vector>

#include "data/dataset_texts.h"

namespace phasefusion::data {

// What a labels row says about a clip. Either a free description (CMU's index text) or a
// content/style pair (Bandai Namco). Other columns are kept in meta.json but make no caption.
struct ClipLabels {
    std::string description;  // free text; empty when absent
    std::string content;      // e.g. "walk-turn-left"
    std::string style;        // e.g. "elderly"; empty or "normal" for neutral
};

// A few natural captions for a clip, e.g. content walk-turn-left, style elderly:
//   "an elderly person walks and turns left", "a person walks and turns left like an elderly person",
//   "someone walks forward and then turns left, moving like an elderly person".
// Unknown labels still make sentences: "spin-jump" gives "a person does a spin jump".
std::vector<Caption> captions_for_labels(const ClipLabels& labels);

// Lower-cased words with a coarse part-of-speech tag ("walk/VERB"), in the spirit of HumanML3D's
// spaCy tokens: verbs are lemmatised through a small motion lexicon; the VIP word lists of the
// Guo et al. evaluator keep their own categories downstream.
std::vector<std::string> tag_tokens(const std::string& caption);

}  // namespace phasefusion::data
