#include "text/clip_tokenizer.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <queue>

#include "core/error.h"
#include "text/clip_text_clean.h"
#include "text/unicode_text.h"

namespace phasefusion::text {
namespace {

constexpr int kMergeCount             = 49152 - 256 - 2;  // simple_tokenizer: merges[1:49152-256-2+1]
constexpr std::size_t kMaxVocabBytes  = 64u << 20;        // the real file inflates to 1.6 MB
constexpr std::size_t kMaxCachedWords = 1u << 16;         // BPE results kept per tokenizer
constexpr const char* kStartText      = "<|startoftext|>";
constexpr const char* kEndText        = "<|endoftext|>";

std::string read_gzip(const std::filesystem::path& path) {
    const Where where{path.string(), 0, ""};
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(ErrorKind::Io, where,
                    fmt::format("cannot open the CLIP vocabulary: {}; pass --vocab with the path of "
                                "bpe_simple_vocab_16e6.txt.gz from openai/CLIP",
                                std::strerror(errno)));
    std::string packed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    PF_EXPECT_INPUT(packed.size() >= 2 && static_cast<unsigned char>(packed[0]) == 0x1F &&
                        static_cast<unsigned char>(packed[1]) == 0x8B,
                    where, "not a gzip file (expected bpe_simple_vocab_16e6.txt.gz from openai/CLIP)");

    std::string out;
    z_stream zs{};
    PF_CHECK(inflateInit2(&zs, 15 + 16) == Z_OK, "inflateInit2");
    zs.next_in  = reinterpret_cast<Bytef*>(packed.data());
    zs.avail_in = static_cast<uInt>(packed.size());
    char buffer[1 << 16];
    int rc = Z_OK;
    while (true) {
        zs.next_out  = reinterpret_cast<Bytef*>(buffer);
        zs.avail_out = sizeof buffer;
        rc           = inflate(&zs, Z_NO_FLUSH);
        out.append(buffer, sizeof buffer - zs.avail_out);
        if (out.size() > kMaxVocabBytes) {
            inflateEnd(&zs);
            PF_FAIL_INPUT(where, "inflates to more than {} MiB; not a CLIP vocabulary", kMaxVocabBytes >> 20);
        }
        if (rc == Z_STREAM_END) {
            if (zs.avail_in == 0) break;
            inflateReset(&zs);  // concatenated gzip members, as gzip.open reads them
            continue;
        }
        if (rc != Z_OK) {
            const std::string why = zs.msg ? zs.msg : "unexpected end of data";
            inflateEnd(&zs);
            PF_FAIL_INPUT(where, "corrupt gzip data ({}); download bpe_simple_vocab_16e6.txt.gz again", why);
        }
        if (zs.avail_in == 0 && zs.avail_out != 0) {
            inflateEnd(&zs);
            PF_FAIL_INPUT(where, "truncated gzip data; download bpe_simple_vocab_16e6.txt.gz again");
        }
    }
    inflateEnd(&zs);
    return out;
}

std::vector<std::string_view> split_ascii_whitespace(std::string_view line) {
    const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; };
    std::vector<std::string_view> parts;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) parts.push_back(line.substr(start, i - start));
    }
    return parts;
}

}  // namespace

std::vector<ByteSymbol> clip_bytes_to_unicode() {
    std::vector<ByteSymbol> out;
    std::vector<bool> printable(256, false);
    for (int b = '!'; b <= '~'; ++b) printable[b] = true;
    for (int b = 0xA1; b <= 0xAC; ++b) printable[b] = true;
    for (int b = 0xAE; b <= 0xFF; ++b) printable[b] = true;
    for (int b = 0; b < 256; ++b)
        if (printable[b]) out.push_back({static_cast<unsigned char>(b), static_cast<char32_t>(b)});
    char32_t next = 256;
    for (int b = 0; b < 256; ++b)
        if (!printable[b]) out.push_back({static_cast<unsigned char>(b), next++});
    return out;
}

struct ClipTokenizer::Vocabulary {
    std::vector<std::string> tokens;               // id -> vocabulary entry (UTF-8)
    std::unordered_map<std::string, int> ids;      // entry -> id (the last duplicate wins, as dict(zip()))
    int byte_id[256]     = {};                     // byte -> id of its symbol
    int byte_eow_id[256] = {};                     // byte -> id of its symbol + "</w>"
    std::unordered_map<std::uint64_t, int> ranks;  // (left id, right id) -> merge rank
    std::vector<int> merged_id;                    // rank -> id of the merged symbol
    int start_id = 0;
    int end_id   = 0;
};

struct ClipTokenizer::Cache {
    std::mutex mutex;
    std::unordered_map<std::string, std::vector<int>> words;
};

namespace {
std::uint64_t pair_key(int left, int right) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(left)) << 32 |
           static_cast<std::uint32_t>(right);
}
}  // namespace

ClipTokenizer ClipTokenizer::from_file(const std::filesystem::path& vocab_gz) {
    const std::string data = read_gzip(vocab_gz);
    const std::string file = vocab_gz.string();

    // Lines 2 .. 48895 of the file (1-based) are the merges; line 1 is a version header.
    std::vector<std::string_view> lines;
    lines.reserve(kMergeCount + 2);
    for (std::size_t pos = 0;
         pos <= data.size() && lines.size() < static_cast<std::size_t>(kMergeCount) + 1;) {
        std::size_t end = data.find('\n', pos);
        if (end == std::string::npos) end = data.size();
        lines.emplace_back(data.data() + pos, end - pos);
        pos = end + 1;
    }
    PF_EXPECT_INPUT(lines.size() == static_cast<std::size_t>(kMergeCount) + 1,
                    (Where{file, static_cast<long>(lines.size()), ""}),
                    "the vocabulary ends after {} lines; CLIP's has a header line and at least {} merges",
                    lines.size(), kMergeCount);

    auto vocab           = std::make_unique<Vocabulary>();
    const auto add_token = [&](std::string token) {
        const int id      = static_cast<int>(vocab->tokens.size());
        vocab->ids[token] = id;
        vocab->tokens.push_back(std::move(token));
        return id;
    };
    const std::vector<ByteSymbol> symbols = clip_bytes_to_unicode();
    for (const ByteSymbol& s : symbols)
        vocab->byte_id[s.byte] = add_token(encode_utf8(std::u32string(1, s.symbol)));
    for (const ByteSymbol& s : symbols)
        vocab->byte_eow_id[s.byte] = add_token(encode_utf8(std::u32string(1, s.symbol)) + "</w>");

    std::vector<std::pair<std::string, std::string>> merges;
    merges.reserve(kMergeCount);
    for (int m = 0; m < kMergeCount; ++m) {
        const std::string_view line = lines[static_cast<std::size_t>(m) + 1];
        const Where where{file, m + 2, ""};
        PF_EXPECT_INPUT(decode_utf8_strict(line).has_value(), where, "not valid UTF-8");
        const std::vector<std::string_view> parts = split_ascii_whitespace(line);
        PF_EXPECT_INPUT(parts.size() == 2, where,
                        "expected a merge: two symbols separated by a space, got {} fields", parts.size());
        merges.emplace_back(std::string(parts[0]), std::string(parts[1]));
        add_token(std::string(parts[0]) + std::string(parts[1]));
    }
    vocab->start_id = add_token(kStartText);
    vocab->end_id   = add_token(kEndText);

    vocab->merged_id.resize(merges.size());
    for (std::size_t rank = 0; rank < merges.size(); ++rank) {
        const auto& [left, right] = merges[rank];
        auto l                    = vocab->ids.find(left);
        auto r                    = vocab->ids.find(right);
        // A merge whose halves are not vocabulary entries can never apply: no word holds them.
        if (l == vocab->ids.end() || r == vocab->ids.end()) continue;
        vocab->ranks[pair_key(l->second, r->second)] = static_cast<int>(rank);
        vocab->merged_id[rank]                       = vocab->ids.at(left + right);
    }
    return ClipTokenizer(std::move(vocab));
}

ClipTokenizer::ClipTokenizer(std::unique_ptr<const Vocabulary> vocab)
    : vocab_(std::move(vocab)), cache_(std::make_unique<Cache>()) {}
ClipTokenizer::ClipTokenizer(ClipTokenizer&&) noexcept            = default;
ClipTokenizer& ClipTokenizer::operator=(ClipTokenizer&&) noexcept = default;
ClipTokenizer::~ClipTokenizer()                                   = default;

int ClipTokenizer::start_token() const {
    return vocab_->start_id;
}
int ClipTokenizer::end_token() const {
    return vocab_->end_id;
}
int ClipTokenizer::vocab_size() const {
    return static_cast<int>(vocab_->tokens.size());
}

const std::string& ClipTokenizer::token_text(int id) const {
    PF_CHECK(id >= 0 && id < vocab_size(), "token id {} out of range", id);
    return vocab_->tokens[static_cast<std::size_t>(id)];
}

namespace {

// simple_tokenizer.bpe's loop as written: find the lowest-ranked adjacent pair, merge it everywhere
// left to right, repeat. O(length x merges): the reference for the heap version below.
template <typename Ranks>
std::vector<int> merge_reference(std::vector<int> word, const Ranks& ranks,
                                 const std::vector<int>& merged_id) {
    std::vector<int> next;
    while (word.size() > 1) {
        int best          = std::numeric_limits<int>::max();
        std::uint64_t key = 0;
        for (std::size_t i = 0; i + 1 < word.size(); ++i) {
            const std::uint64_t k = pair_key(word[i], word[i + 1]);
            auto it               = ranks.find(k);
            if (it != ranks.end() && it->second < best) {
                best = it->second;
                key  = k;
            }
        }
        if (best == std::numeric_limits<int>::max()) break;
        const int first  = static_cast<int>(key >> 32);
        const int second = static_cast<int>(key & 0xFFFFFFFFu);
        next.clear();
        for (std::size_t i = 0; i < word.size();) {
            if (word[i] == first && i + 1 < word.size() && word[i + 1] == second) {
                next.push_back(merged_id[static_cast<std::size_t>(best)]);
                i += 2;
            } else {
                next.push_back(word[i++]);
            }
        }
        word.swap(next);
    }
    return word;
}

// The same merges in O(length log length), for long words (a caption of CJK text without spaces
// is one word): a heap of (rank, left position) over a linked list of symbols. All occurrences of
// the lowest rank are merged left to right before any pair they create is considered, exactly as
// the reference loop does.
template <typename Ranks>
std::vector<int> merge_heap(const std::vector<int>& word, const Ranks& ranks,
                            const std::vector<int>& merged_id) {
    const int n = static_cast<int>(word.size());
    std::vector<int> id(word), prev(word.size()), next(word.size());
    std::vector<char> alive(word.size(), 1);
    for (int i = 0; i < n; ++i) {
        prev[static_cast<std::size_t>(i)] = i - 1;
        next[static_cast<std::size_t>(i)] = i + 1 < n ? i + 1 : -1;
    }
    using Entry = std::pair<int, int>;  // (rank, left position)
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
    const auto at      = [](std::vector<int>& v, int i) -> int& { return v[static_cast<std::size_t>(i)]; };
    const auto push_at = [&](int left) {
        if (left < 0 || at(next, left) < 0) return;
        auto it = ranks.find(pair_key(at(id, left), at(id, at(next, left))));
        if (it != ranks.end()) heap.emplace(it->second, left);
    };
    for (int i = 0; i + 1 < n; ++i) push_at(i);
    std::vector<int> positions, merged;
    while (!heap.empty()) {
        const int rank = heap.top().first;
        positions.clear();
        while (!heap.empty() && heap.top().first == rank) {
            positions.push_back(heap.top().second);
            heap.pop();
        }
        std::sort(positions.begin(), positions.end());
        positions.erase(std::unique(positions.begin(), positions.end()), positions.end());
        merged.clear();
        const int result = merged_id[static_cast<std::size_t>(rank)];
        for (int p : positions) {
            // Still this pair here? (Stale entries, and the right half of an overlapping A A A.)
            if (!alive[static_cast<std::size_t>(p)] || at(next, p) < 0) continue;
            auto it = ranks.find(pair_key(at(id, p), at(id, at(next, p))));
            if (it == ranks.end() || it->second != rank) continue;
            const int q                        = at(next, p);
            at(id, p)                          = result;
            alive[static_cast<std::size_t>(q)] = 0;
            at(next, p)                        = at(next, q);
            if (at(next, q) >= 0) at(prev, at(next, q)) = p;
            merged.push_back(p);
        }
        for (int p : merged) {
            push_at(at(prev, p));
            push_at(p);
        }
    }
    std::vector<int> out;
    for (int i = 0; i >= 0; i = at(next, i)) out.push_back(at(id, i));
    return out;
}

constexpr std::size_t kHeapMergeFrom = 32;  // symbols; shorter words take the plain loop

}  // namespace

std::vector<int> ClipTokenizer::encode_word(std::string_view piece, bool reference_algorithm) const {
    std::vector<int> word;
    word.reserve(piece.size());
    for (std::size_t i = 0; i < piece.size(); ++i) {
        const auto b = static_cast<unsigned char>(piece[i]);
        word.push_back(i + 1 == piece.size() ? vocab_->byte_eow_id[b] : vocab_->byte_id[b]);
    }
    if (reference_algorithm || word.size() < kHeapMergeFrom)
        return merge_reference(std::move(word), vocab_->ranks, vocab_->merged_id);
    return merge_heap(word, vocab_->ranks, vocab_->merged_id);
}

std::vector<int> ClipTokenizer::bpe(std::string_view piece) const {
    // simple_tokenizer's cache starts with the two special tokens, so they come out whole.
    if (piece == kStartText) return {vocab_->start_id};
    if (piece == kEndText) return {vocab_->end_id};
    {
        std::lock_guard lock(cache_->mutex);
        if (auto it = cache_->words.find(std::string(piece)); it != cache_->words.end()) return it->second;
    }
    std::vector<int> word = encode_word(piece);
    {
        std::lock_guard lock(cache_->mutex);
        if (cache_->words.size() >= kMaxCachedWords) cache_->words.clear();
        cache_->words.emplace(std::string(piece), word);
    }
    return word;
}

std::vector<int> ClipTokenizer::encode(std::string_view text) const {
    PF_EXPECT_INPUT(text.size() <= kMaxTextBytes, (Where{"", 0, "text"}),
                    "the caption is {} bytes; at most {} are tokenized (CLIP reads 77 tokens)", text.size(),
                    kMaxTextBytes);
    std::vector<int> ids;
    for (const std::u32string& piece : clip_pretokenize(clip_clean_text(text))) {
        const std::vector<int> word = bpe(encode_utf8(piece));
        ids.insert(ids.end(), word.begin(), word.end());
    }
    return ids;
}

std::vector<int> ClipTokenizer::tokenize(std::string_view text, int context_length) const {
    PF_EXPECT_INPUT(context_length >= 1, (Where{"", 0, "context_length"}), "must be at least 1, got {}",
                    context_length);
    std::vector<int> ids{vocab_->start_id};
    const std::vector<int> body = encode(text);
    ids.insert(ids.end(), body.begin(), body.end());
    ids.push_back(vocab_->end_id);
    if (ids.size() > static_cast<std::size_t>(context_length)) {
        ids.resize(static_cast<std::size_t>(context_length));
        ids.back() = vocab_->end_id;
    }
    return ids;
}

}  // namespace phasefusion::text
