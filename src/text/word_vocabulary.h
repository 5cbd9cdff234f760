#pragma once

#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace phasefusion::text {

// The built-in text encoder's vocabulary: lowercased words of the training captions. A word is a
// run of ASCII letters, digits and apostrophes (other bytes, UTF-8 included, separate words; a
// non-ASCII run becomes its own word so it can still be learned). Id 0 is padding, 1 is <unk>,
// then words in order of decreasing count (ties: alphabetical), so building is deterministic.
// Torch-free; stored in the model bundle as text (one word a line).
class WordVocabulary {
  public:
    static constexpr int kPad = 0, kUnknown = 1;

    // Words seen fewer than min_count times map to <unk>.
    static WordVocabulary from_captions(const std::vector<std::string>& captions, int min_count = 1);
    // The bundle form; BadInput naming `source` for an empty or malformed list.
    static WordVocabulary parse(std::string_view text, const std::string& source);
    std::string serialize() const;

    static std::vector<std::string> split_words(std::string_view caption);
    // Ids of the first max_tokens words; never empty ([<unk>] for a caption with no word).
    std::vector<int> encode(std::string_view caption, int max_tokens) const;
    int size() const { return static_cast<int>(words_.size()); }
    const std::string& word(int id) const { return words_.at(id); }

  private:
    void build_index();

    std::vector<std::string> words_;  // by id; [0] "<pad>", [1] "<unk>"
    std::unordered_map<std::string, int> index_;
};

}  // namespace phasefusion::text
