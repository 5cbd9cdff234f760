#include "text/word_vocabulary.h"

#include <algorithm>
#include <map>

#include "core/error.h"

namespace phasefusion::text {

std::vector<std::string> WordVocabulary::split_words(std::string_view caption) {
    std::vector<std::string> out;
    std::string cur;
    int cur_kind = 0;  // 0 none, 1 ASCII word, 2 non-ASCII run
    auto flush   = [&] {
        if (!cur.empty()) out.push_back(cur);
        cur.clear();
        cur_kind = 0;
    };
    for (char ch : caption) {
        auto c   = static_cast<unsigned char>(ch);
        int kind = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '\'' ? 1
                   : c >= 0x80                                                                             ? 2
                               : 0;
        if (kind != cur_kind) flush();
        if (kind == 0) continue;
        cur_kind = kind;
        cur += kind == 1 && c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : static_cast<char>(c);
    }
    flush();
    return out;
}

WordVocabulary WordVocabulary::from_captions(const std::vector<std::string>& captions, int min_count) {
    std::map<std::string, int> counts;
    for (const auto& c : captions)
        for (auto& w : split_words(c)) ++counts[w];
    std::vector<std::pair<std::string, int>> sorted(counts.begin(), counts.end());
    std::stable_sort(sorted.begin(), sorted.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    WordVocabulary v;
    v.words_ = {"<pad>", "<unk>"};
    for (const auto& [w, n] : sorted)
        if (n >= min_count) v.words_.push_back(w);
    v.build_index();
    return v;
}

WordVocabulary WordVocabulary::parse(std::string_view text, const std::string& source) {
    WordVocabulary v;
    // The bundled model's list is 28k words, parsed on every generate: one allocation each.
    v.words_.reserve(static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        v.words_.emplace_back(text.substr(pos, end - pos));
        pos = end + 1;
    }
    PF_EXPECT_INPUT(v.words_.size() >= 2 && v.words_[0] == "<pad>" && v.words_[1] == "<unk>",
                    (Where{source, 0, "text.vocabulary"}),
                    "not a word vocabulary (expected <pad>, <unk> first)");
    for (size_t i = 0; i < v.words_.size(); ++i)
        PF_EXPECT_INPUT(!v.words_[i].empty(), (Where{source, static_cast<long>(i + 1), "text.vocabulary"}),
                        "empty word");
    v.build_index();
    return v;
}

void WordVocabulary::build_index() {
    index_.clear();
    index_.reserve(words_.size());
    for (size_t i = 0; i < words_.size(); ++i) index_.emplace(words_[i], static_cast<int>(i));
}

std::string WordVocabulary::serialize() const {
    std::string out;
    for (size_t i = 0; i < words_.size(); ++i) out += (i ? "\n" : "") + words_[i];
    return out;
}

std::vector<int> WordVocabulary::encode(std::string_view caption, int max_tokens) const {
    std::vector<int> ids;
    for (auto& w : split_words(caption)) {
        if (static_cast<int>(ids.size()) >= max_tokens) break;
        auto it = index_.find(w);
        ids.push_back(it == index_.end() || it->second < 2 ? kUnknown : it->second);
    }
    if (ids.empty()) ids.push_back(kUnknown);
    return ids;
}

}  // namespace phasefusion::text
