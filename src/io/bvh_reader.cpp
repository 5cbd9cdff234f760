#include "io/bvh_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <deque>
#include <system_error>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/float_chars.h"
#include "motion/euler.h"

namespace phasefusion::io {
namespace {

constexpr std::array<std::string_view, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                           "Xrotation", "Yrotation", "Zrotation"};

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

// Accepts what from_chars accepts plus a leading '+'; "nan"/"inf" parse (callers reject them with a
// message of their own).
bool parse_number(std::string_view text, double& out) {
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    if (text.empty()) return false;
    auto [ptr, ec] = float_from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && ptr == text.data() + text.size();
}

struct Token {
    std::string_view text;
    long line;
};

// The text as lines (\n or \r\n; a stray \r counts as blank space). Files with bare \r line
// ends (classic Mac) are split on \r instead. Lines are found by a forward cursor rather than an
// index: an index costs 16 bytes per line, 16 GiB for a 1 GiB file of line ends, while the
// parser only ever moves forward (or back to a line it just read, for a message).
class Lines {
  public:
    explicit Lines(std::string_view text) : text_(text) {
        eol_   = text.find('\n') == std::string_view::npos && text.find('\r') != std::string_view::npos ? '\r'
                                                                                                        : '\n';
        count_ = static_cast<long>(std::count(text.begin(), text.end(), eol_)) +
                 (!text.empty() && text.back() != eol_ ? 1 : 0);
    }
    long count() const { return count_; }
    std::string_view at(long line) const {  // 1-based, <= count()
        if (line < cursor_line_) {
            cursor_line_ = 1;
            cursor_pos_  = 0;
            cursor_end_  = std::string_view::npos;
        }
        while (cursor_line_ < line) {
            cursor_pos_ = end_of(cursor_pos_) + 1;
            cursor_end_ = std::string_view::npos;
            ++cursor_line_;
        }
        if (cursor_pos_ > text_.size()) return {};
        if (cursor_end_ == std::string_view::npos) cursor_end_ = end_of(cursor_pos_);
        return text_.substr(cursor_pos_, cursor_end_ - cursor_pos_);
    }

  private:
    size_t end_of(size_t start) const {
        if (cursor_end_ != std::string_view::npos && start == cursor_pos_) return cursor_end_;
        size_t end = text_.find(eol_, start);
        return end == std::string_view::npos ? text_.size() : end;
    }

    std::string_view text_;
    char eol_                  = '\n';
    long count_                = 0;
    mutable long cursor_line_  = 1;  // the cursor is at the start of this line
    mutable size_t cursor_pos_ = 0;
    mutable size_t cursor_end_ = std::string_view::npos;  // its end, once found
};

std::vector<std::string_view> split_words(std::string_view line) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

// Tokens of the HIERARCHY part; braces are tokens of their own even when glued to a word.
class TokenStream {
  public:
    explicit TokenStream(const Lines& lines) : lines_(lines) {}

    // Next token without consuming it; nullopt at the end of the text.
    std::optional<Token> peek() {
        fill();
        if (pending_.empty()) return std::nullopt;
        return pending_.front();
    }
    std::optional<Token> next() {
        auto t = peek();
        if (t) pending_.pop_front();
        return t;
    }
    // The rest of the current token's line, consumed (for names and channel lists).
    std::vector<Token> rest_of_line(long line) {
        fill();
        std::vector<Token> out;
        while (!pending_.empty() && pending_.front().line == line) {
            out.push_back(pending_.front());
            pending_.pop_front();
        }
        return out;
    }
    long last_line() const { return lines_.count(); }

  private:
    void fill() {
        while (pending_.empty() && line_ < lines_.count()) {
            ++line_;
            for (std::string_view word : split_words(lines_.at(line_))) {
                size_t i = 0;
                while (i < word.size()) {
                    size_t brace = word.find_first_of("{}", i);
                    if (brace == std::string_view::npos) brace = word.size();
                    if (brace > i) pending_.push_back({word.substr(i, brace - i), line_});
                    if (brace < word.size()) pending_.push_back({word.substr(brace, 1), line_});
                    i = brace + 1;
                }
            }
        }
    }

    const Lines& lines_;
    std::deque<Token> pending_;  // tokens of the current line not yet consumed (deque: O(1) pop_front)
    long line_ = 0;
};

class Parser {
  public:
    Parser(std::string_view text, const std::string& source, const BVHReadOptions& options)
        : lines_(text), tokens_(lines_), source_(source), options_(options) {}

    BVHFile parse() {
        bvh_.source = source_;
        expect_keyword("HIERARCHY", "a BVH file starts with HIERARCHY");
        auto root = tokens_.next();
        if (!root)
            fail(tokens_.last_line(), "the file ends after HIERARCHY: no ROOT joint (the file is truncated)");
        PF_EXPECT_INPUT(iequals(root->text, "ROOT"), at(root->line),
                        "expected ROOT after HIERARCHY, found '{}' (the skeleton has no joints)", root->text);
        parse_joint(*root, -1);
        auto after = tokens_.next();
        if (!after) {
            fail(tokens_.last_line(),
                 "no MOTION section after the HIERARCHY: the file is truncated or holds only a skeleton "
                 "(add 'MOTION', 'Frames: N', 'Frame Time: SECONDS' and N lines of values)");
        }
        if (iequals(after->text, "ROOT"))
            fail(after->line, "a second ROOT: only one skeleton per file is supported (split the file)");
        if (after->text == "}")
            fail(after->line, "'}' without a matching '{': the braces of the HIERARCHY are unbalanced");
        PF_EXPECT_INPUT(iequals(after->text, "MOTION"), at(after->line),
                        "expected MOTION after the HIERARCHY, found '{}'", after->text);
        PF_EXPECT_INPUT(tokens_.rest_of_line(after->line).empty(), at(after->line),
                        "unexpected text after MOTION on the same line");
        parse_motion(after->line + 1);
        bvh_.position_mode = options_.position_mode == PositionChannelMode::Auto ? infer_position_mode(bvh_)
                                                                                 : options_.position_mode;
        return std::move(bvh_);
    }

  private:
    Where at(long line) const { return Where{source_, line, ""}; }

    [[noreturn]] void fail(long line, const std::string& message) const {
        throw Error(ErrorKind::BadInput, at(line), message);
    }

    void expect_keyword(std::string_view keyword, std::string_view why) {
        auto t = tokens_.next();
        if (!t)
            fail(std::max(1L, tokens_.last_line()),
                 fmt::format("empty file: expected {} ({})", keyword, why));
        PF_EXPECT_INPUT(iequals(t->text, keyword), at(t->line), "expected {}, found '{}' ({})", keyword,
                        t->text, why);
    }

    // Reads "{ ... }" of a ROOT/JOINT/End Site whose keyword token is `keyword`.
    void parse_joint(const Token& keyword, int parent, int depth = 0) {
        const bool end_site = iequals(keyword.text, "End");
        BVHJoint joint;
        joint.parent             = parent;
        joint.line               = keyword.line;
        std::vector<Token> words = tokens_.rest_of_line(keyword.line);
        bool brace_on_line       = !words.empty() && words.back().text == "{";
        if (brace_on_line) words.pop_back();
        if (end_site) {
            PF_EXPECT_INPUT(words.size() == 1 && iequals(words[0].text, "Site"), at(keyword.line),
                            "expected 'End Site'");
            joint.name     = bvh_.joints[parent].name + "_End";
            joint.end_site = true;
        } else {
            PF_EXPECT_INPUT(!words.empty(), at(keyword.line), "{} without a name: write '{} NAME'",
                            keyword.text, keyword.text);
            for (const Token& w : words) {
                PF_EXPECT_INPUT(w.text != "{" && w.text != "}", at(keyword.line),
                                "unexpected '{}' in the name of a {}", w.text, keyword.text);
                if (!joint.name.empty()) joint.name += ' ';
                joint.name += w.text;
            }
        }
        if (!brace_on_line) {
            auto open = tokens_.next();
            if (!open) truncated_in(joint.name, keyword.line);
            PF_EXPECT_INPUT(open->text == "{", at(open->line), "expected '{{' after '{} {}', found '{}'",
                            keyword.text, joint.name, open->text);
        }
        // Nesting is bounded too: the parser recurses once per level.
        PF_EXPECT_INPUT(depth < options_.limits.max_depth, at(keyword.line),
                        "joints nested more than {} deep: refusing to read such a skeleton (raise "
                        "BVHLimits::max_depth if it is genuine)",
                        options_.limits.max_depth);
        PF_EXPECT_INPUT(static_cast<long>(bvh_.joints.size()) < options_.limits.max_joints, at(keyword.line),
                        "more than {} joints (End Sites included): refusing to read such a skeleton "
                        "(raise BVHLimits::max_joints if it is genuine)",
                        options_.limits.max_joints);
        const int index = static_cast<int>(bvh_.joints.size());
        bvh_.joints.push_back(std::move(joint));

        bool have_offset = false, have_channels = false;
        for (;;) {
            auto t = tokens_.next();
            if (!t) truncated_in(bvh_.joints[index].name, keyword.line);
            if (t->text == "}") break;
            if (iequals(t->text, "OFFSET")) {
                PF_EXPECT_INPUT(!have_offset, at(t->line), "a second OFFSET in '{}'",
                                bvh_.joints[index].name);
                bvh_.joints[index].offset = parse_offset(*t, bvh_.joints[index].name);
                have_offset               = true;
            } else if (iequals(t->text, "CHANNELS")) {
                PF_EXPECT_INPUT(!end_site, at(t->line), "an End Site cannot have CHANNELS (under '{}')",
                                bvh_.joints[parent].name);
                PF_EXPECT_INPUT(!have_channels, at(t->line), "a second CHANNELS in '{}'",
                                bvh_.joints[index].name);
                parse_channels(*t, index);
                have_channels = true;
            } else if (iequals(t->text, "JOINT") || iequals(t->text, "End")) {
                PF_EXPECT_INPUT(!end_site, at(t->line), "an End Site cannot have children");
                parse_joint(*t, index, depth + 1);
            } else if (iequals(t->text, "MOTION")) {
                fail(t->line,
                     fmt::format("MOTION while '{}' (line {}) is still open: a '}}' is missing in the "
                                 "HIERARCHY (unbalanced braces)",
                                 bvh_.joints[index].name, keyword.line));
            } else if (t->text == "{") {
                fail(t->line, fmt::format("unexpected '{{' inside '{}': the braces are unbalanced",
                                          bvh_.joints[index].name));
            } else {
                fail(t->line, fmt::format("unexpected '{}' inside '{}': expected OFFSET, CHANNELS, JOINT, "
                                          "End Site or '}}'",
                                          t->text, bvh_.joints[index].name));
            }
        }
        PF_EXPECT_INPUT(have_offset, at(keyword.line), "'{}' has no OFFSET: every joint needs 'OFFSET X Y Z'",
                        bvh_.joints[index].name);
    }

    [[noreturn]] void truncated_in(const std::string& name, long line) const {
        fail(
            std::max(1L, tokens_.last_line()),
            fmt::format("the file ends inside '{}' (opened at line {}): it is truncated or a '}}' is missing",
                        name.size() > 60 ? name.substr(0, 60) + "..." : name, line));
    }

    motion::Vec3 parse_offset(const Token& keyword, const std::string& joint) {
        std::vector<Token> words = tokens_.rest_of_line(keyword.line);
        PF_EXPECT_INPUT(words.size() == 3, at(keyword.line),
                        "OFFSET of '{}' has {} values, expected 3 (X Y Z)", joint, words.size());
        std::array<double, 3> v{};
        for (int i = 0; i < 3; ++i) {
            PF_EXPECT_INPUT(parse_number(words[i].text, v[i]), at(keyword.line),
                            "OFFSET of '{}': '{}' is not a number", joint, words[i].text);
            PF_EXPECT_INPUT(std::isfinite(v[i]), at(keyword.line),
                            "OFFSET of '{}': '{}' is not a finite number", joint, words[i].text);
        }
        return {v[0], v[1], v[2]};
    }

    void parse_channels(const Token& keyword, int index) {
        BVHJoint& joint          = bvh_.joints[index];
        std::vector<Token> words = tokens_.rest_of_line(keyword.line);
        PF_EXPECT_INPUT(!words.empty(), at(keyword.line),
                        "CHANNELS of '{}' without a count: write 'CHANNELS N "
                        "NAME...'",
                        joint.name);
        long n = 0;
        auto [ptr, ec] =
            std::from_chars(words[0].text.data(), words[0].text.data() + words[0].text.size(), n);
        PF_EXPECT_INPUT(ec == std::errc() && ptr == words[0].text.data() + words[0].text.size(),
                        at(keyword.line), "CHANNELS of '{}': '{}' is not a channel count", joint.name,
                        words[0].text);
        PF_EXPECT_INPUT(n >= 0 && n <= 6, at(keyword.line), "CHANNELS of '{}': {} channels, expected 0 to 6",
                        joint.name, n);
        PF_EXPECT_INPUT(static_cast<long>(words.size()) - 1 == n, at(keyword.line),
                        "CHANNELS {} of '{}' lists {} channel names: the count and the names must agree", n,
                        joint.name, words.size() - 1);
        for (size_t i = 1; i < words.size(); ++i) {
            auto c = parse_bvh_channel(words[i].text);
            PF_EXPECT_INPUT(
                c.has_value(), at(keyword.line),
                "unknown channel '{}' of '{}': expected Xposition, Yposition, Zposition, Xrotation, "
                "Yrotation or Zrotation",
                words[i].text, joint.name);
            PF_EXPECT_INPUT(
                std::find(joint.channels.begin(), joint.channels.end(), *c) == joint.channels.end(),
                at(keyword.line), "channel {} listed twice for '{}'", words[i].text, joint.name);
            joint.channels.push_back(*c);
        }
        joint.first_channel = bvh_.n_channels;
        bvh_.n_channels += static_cast<int>(n);
    }

    // Skips blank lines; returns 0 at the end of the text.
    long next_nonblank(long line) const {
        while (line <= lines_.count() && split_words(lines_.at(line)).empty()) ++line;
        return line <= lines_.count() ? line : 0;
    }

    void parse_motion(long line) {
        const long last = lines_.count();
        line            = next_nonblank(line);
        if (line == 0)
            fail(last, "the file ends after MOTION: 'Frames: N' is missing (the file is truncated)");
        {
            auto words = split_words(lines_.at(line));
            // "Frames: 265", "Frames:265" and "Frames : 265" all occur.
            std::string joined;
            for (auto w : words) joined += w;
            PF_EXPECT_INPUT(joined.size() > 7 && iequals(std::string_view(joined).substr(0, 7), "Frames:"),
                            at(line), "expected 'Frames: N' after MOTION, found '{}'", lines_.at(line));
            std::string_view count = std::string_view(joined).substr(7);
            long long n            = 0;
            auto [ptr, ec]         = std::from_chars(count.data(), count.data() + count.size(), n);
            PF_EXPECT_INPUT(ec == std::errc() && ptr == count.data() + count.size() && n >= 0, at(line),
                            "Frames: '{}' is not a frame count (a whole number >= 0)", count);
            // Compared by division so that a absurd Frames count cannot overflow.
            PF_EXPECT_INPUT(
                n <= options_.limits.max_values / std::max(1, bvh_.n_channels) && n <= 2'000'000'000,
                at(line),
                "{} frames of {} channels is more than {} values: refusing to read it (split the clip "
                "or raise BVHLimits::max_values)",
                n, bvh_.n_channels, options_.limits.max_values);
            bvh_.n_frames = static_cast<int>(n);
        }
        const long frames_line = line;
        line                   = next_nonblank(line + 1);
        if (line == 0)
            fail(last, "the file ends after Frames: 'Frame Time: SECONDS' is missing (it is truncated)");
        {
            auto words = split_words(lines_.at(line));
            std::string joined;
            for (auto w : words) joined += w;
            PF_EXPECT_INPUT(
                joined.size() > 10 && iequals(std::string_view(joined).substr(0, 10), "FrameTime:"), at(line),
                "expected 'Frame Time: SECONDS' after Frames, found '{}'", lines_.at(line));
            std::string_view seconds = std::string_view(joined).substr(10);
            double dt                = 0;
            PF_EXPECT_INPUT(parse_number(seconds, dt) && std::isfinite(dt) && dt > 0, at(line),
                            "Frame Time '{}' is not a positive number of seconds (30 fps is 0.0333333)",
                            seconds);
            bvh_.frame_time = dt;
        }

        // Column -> joint, for messages naming the channel.
        std::vector<int> column_joint(bvh_.n_channels);
        for (int j = 0; j < static_cast<int>(bvh_.joints.size()); ++j)
            for (size_t c = 0; c < bvh_.joints[j].channels.size(); ++c)
                column_joint[bvh_.joints[j].first_channel + c] = j;
        auto channel_name = [&](int column) {
            const BVHJoint& j = bvh_.joints[column_joint[column]];
            return fmt::format("{} of '{}'", to_string(j.channels[column - j.first_channel]), j.name);
        };

        const int n_channels = bvh_.n_channels;
        bvh_.values.resize(static_cast<size_t>(bvh_.n_frames) * n_channels);
        for (int f = 0; f < bvh_.n_frames; ++f) {
            line = next_nonblank(line + 1);
            if (line == 0) {
                fail(last, fmt::format("the file ends after {} of {} frames (Frames: {} at line {}): it is "
                                       "truncated, or Frames is wrong",
                                       f, bvh_.n_frames, bvh_.n_frames, frames_line));
            }
            std::string_view text = lines_.at(line);
            double* row           = bvh_.values.data() + static_cast<size_t>(f) * n_channels;
            int n_read            = 0;
            size_t i              = 0;
            while (i < text.size()) {
                while (i < text.size() && is_space(text[i])) ++i;
                size_t start = i;
                while (i < text.size() && !is_space(text[i])) ++i;
                if (i == start) break;
                if (n_read >= n_channels) {
                    n_read = n_channels + static_cast<int>(split_words(text.substr(start)).size());
                    break;
                }
                std::string_view word = text.substr(start, i - start);
                double v              = 0;
                PF_EXPECT_INPUT(parse_number(word, v), at(line), "frame {} of {}: '{}' ({}) is not a number",
                                f + 1, bvh_.n_frames, word, channel_name(n_read));
                PF_EXPECT_INPUT(std::isfinite(v), at(line),
                                "frame {} of {}: '{}' ({}) is not a finite number: NaN and infinity are not "
                                "valid motion values",
                                f + 1, bvh_.n_frames, word, channel_name(n_read));
                row[n_read++] = v;
            }
            PF_EXPECT_INPUT(
                n_read == n_channels, at(line),
                "frame {} of {} has {} values, expected {} (one per channel declared in the "
                "HIERARCHY): the line is cut short or the CHANNELS declarations do not match the data",
                f + 1, bvh_.n_frames, n_read, n_channels);
        }
        long extra = next_nonblank(line + 1);
        PF_EXPECT_INPUT(
            extra == 0, at(extra),
            "more frame lines than 'Frames: {}' (line {}) says: fix the Frames count or remove the "
            "extra lines",
            bvh_.n_frames, frames_line);
    }

    Lines lines_;
    TokenStream tokens_;
    std::string source_;
    const BVHReadOptions& options_;
    BVHFile bvh_;
};

// Index of each joint in the hierarchy without End Sites (-1 for End Sites).
std::vector<int> kept_index(const BVHFile& bvh, bool include_end_sites) {
    std::vector<int> kept(bvh.joints.size(), -1);
    int n = 0;
    for (size_t j = 0; j < bvh.joints.size(); ++j)
        if (include_end_sites || !bvh.joints[j].end_site) kept[j] = n++;
    return kept;
}

}  // namespace

std::string_view to_string(BVHChannel channel) {
    return kChannelNames[static_cast<int>(channel)];
}

std::optional<BVHChannel> parse_bvh_channel(std::string_view name) {
    for (size_t i = 0; i < kChannelNames.size(); ++i)
        if (iequals(name, kChannelNames[i])) return static_cast<BVHChannel>(i);
    return std::nullopt;
}

std::string_view to_string(PositionChannelMode mode) {
    switch (mode) {
        case PositionChannelMode::AddToOffset:
            return "add";
        case PositionChannelMode::ReplaceOffset:
            return "replace";
        case PositionChannelMode::Auto:
            return "auto";
    }
    return "?";
}

double BVHFile::fps() const {
    double fps     = 1.0 / frame_time;
    double rounded = std::round(fps);
    return rounded > 0 && std::abs(fps - rounded) <= 1e-4 * rounded ? rounded : fps;
}

int BVHFile::find_joint(std::string_view name) const {
    for (size_t j = 0; j < joints.size(); ++j)
        if (!joints[j].end_site && joints[j].name == name) return static_cast<int>(j);
    return -1;
}

int BVHFile::n_real_joints() const {
    return static_cast<int>(
        std::count_if(joints.begin(), joints.end(), [](const BVHJoint& j) { return !j.end_site; }));
}

BVHFile read_bvh(const std::filesystem::path& path, const BVHReadOptions& options) {
    std::error_code ec;
    auto size = std::filesystem::file_size(path, ec);
    PF_EXPECT_INPUT(
        ec || static_cast<long long>(size) <= options.limits.max_file_bytes, (Where{path.string(), 0, ""}),
        "the file has {} bytes, more than the {} a BVH may have here (raise BVHLimits::max_file_bytes "
        "if it is genuine)",
        size, options.limits.max_file_bytes);
    std::string text = read_file(path);
    return parse_bvh(text, path.string(), options);
}

BVHFile parse_bvh(std::string_view text, const std::string& source, const BVHReadOptions& options) {
    return Parser(text, source, options).parse();
}

PositionChannelMode infer_position_mode(const BVHFile& bvh) {
    if (bvh.n_frames == 0 || bvh.joints.empty()) return PositionChannelMode::AddToOffset;
    int n_votes = 0, n_replace = 0;
    for (size_t j = 1; j < bvh.joints.size(); ++j) {
        const BVHJoint& joint = bvh.joints[j];
        const double size     = motion::norm(joint.offset);
        if (joint.end_site || size <= 1e-6) continue;
        const double offset[3] = {joint.offset.x, joint.offset.y, joint.offset.z};
        bool any = false, equal = true;
        for (size_t c = 0; c < joint.channels.size(); ++c) {
            if (!is_position(joint.channels[c])) continue;
            any      = true;
            double v = bvh.value(0, joint.first_channel + static_cast<int>(c));
            equal =
                equal && std::abs(v - offset[channel_axis(joint.channels[c])]) <= 1e-3 * std::max(1.0, size);
        }
        if (!any) continue;
        ++n_votes;
        n_replace += equal ? 1 : 0;
    }
    if (n_votes > 0)
        return 2 * n_replace >= n_votes ? PositionChannelMode::ReplaceOffset
                                        : PositionChannelMode::AddToOffset;

    const BVHJoint& root   = bvh.joints[0];
    const double offset[3] = {root.offset.x, root.offset.y, root.offset.z};
    int axis               = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(offset[a]) > std::abs(offset[axis])) axis = a;
    if (std::abs(offset[axis]) <= 1e-6) return PositionChannelMode::AddToOffset;
    for (size_t c = 0; c < root.channels.size(); ++c) {
        if (!is_position(root.channels[c]) || channel_axis(root.channels[c]) != axis) continue;
        std::vector<double> column(bvh.n_frames);
        for (int f = 0; f < bvh.n_frames; ++f)
            column[f] = bvh.value(f, root.first_channel + static_cast<int>(c));
        std::nth_element(column.begin(), column.begin() + bvh.n_frames / 2, column.end());
        double median = column[bvh.n_frames / 2];
        return std::abs(median - offset[axis]) < 0.25 * std::abs(offset[axis])
                   ? PositionChannelMode::ReplaceOffset
                   : PositionChannelMode::AddToOffset;
    }
    return PositionChannelMode::AddToOffset;
}

BVHFile with_position_mode(const BVHFile& bvh, PositionChannelMode target) {
    PF_CHECK(target != PositionChannelMode::Auto, "target mode must be AddToOffset or ReplaceOffset");
    PF_CHECK(bvh.position_mode != PositionChannelMode::Auto, "the BVHFile has an unresolved position mode");
    BVHFile out = bvh;
    if (target == bvh.position_mode) return out;
    const double sign = target == PositionChannelMode::AddToOffset ? -1.0 : 1.0;
    for (const BVHJoint& joint : bvh.joints) {
        const double offset[3] = {joint.offset.x, joint.offset.y, joint.offset.z};
        for (size_t c = 0; c < joint.channels.size(); ++c) {
            if (!is_position(joint.channels[c])) continue;
            const int column = joint.first_channel + static_cast<int>(c);
            for (int f = 0; f < bvh.n_frames; ++f)
                out.values[static_cast<size_t>(f) * bvh.n_channels + column] +=
                    sign * offset[channel_axis(joint.channels[c])];
        }
    }
    out.position_mode = target;
    return out;
}

void validate_bvh(const BVHFile& bvh) {
    PF_CHECK(!bvh.joints.empty(), "a BVHFile needs at least one joint");
    PF_CHECK(bvh.position_mode != PositionChannelMode::Auto, "unresolved position mode");
    PF_CHECK(std::isfinite(bvh.frame_time) && bvh.frame_time > 0, "frame_time {} must be > 0",
             bvh.frame_time);
    int column = 0;
    for (size_t j = 0; j < bvh.joints.size(); ++j) {
        const BVHJoint& joint = bvh.joints[j];
        if (j == 0) PF_CHECK(joint.parent == -1 && !joint.end_site, "joint 0 must be a root joint");
        if (j > 0)
            PF_CHECK(joint.parent >= 0 && joint.parent < static_cast<int>(j), "joint {} has parent {}", j,
                     joint.parent);
        if (j > 0) PF_CHECK(!bvh.joints[joint.parent].end_site, "joint {} hangs under an End Site", j);
        PF_CHECK(!joint.end_site || joint.channels.empty(), "End Site {} has channels", j);
        PF_CHECK(joint.first_channel == column || joint.channels.empty(),
                 "joint {} starts at column {}, expected {}", j, joint.first_channel, column);
        column += static_cast<int>(joint.channels.size());
    }
    PF_CHECK(column == bvh.n_channels, "joints declare {} channels, n_channels is {}", column,
             bvh.n_channels);
    PF_CHECK(bvh.values.size() == static_cast<size_t>(bvh.n_frames) * bvh.n_channels,
             "{} values for [{}, {}]", bvh.values.size(), bvh.n_frames, bvh.n_channels);
}

motion::SkeletonHierarchy bvh_skeleton(const BVHFile& bvh, bool include_end_sites) {
    std::vector<int> kept = kept_index(bvh, include_end_sites);
    motion::SkeletonHierarchy skeleton;
    for (size_t j = 0; j < bvh.joints.size(); ++j) {
        if (kept[j] < 0) continue;
        const BVHJoint& joint = bvh.joints[j];
        skeleton.names.push_back(joint.name);
        skeleton.parents.push_back(joint.parent < 0 ? -1 : kept[joint.parent]);
        skeleton.offsets.push_back(joint.offset);
    }
    return skeleton;
}

motion::LocalMotion bvh_local_motion(const BVHFile& bvh, bool include_end_sites) {
    validate_bvh(bvh);
    std::vector<int> kept = kept_index(bvh, include_end_sites);
    const int n_joints    = *std::max_element(kept.begin(), kept.end()) + 1;
    const bool replace    = bvh.position_mode == PositionChannelMode::ReplaceOffset;
    motion::LocalMotion local(bvh.n_frames, n_joints);
    for (int f = 0; f < bvh.n_frames; ++f) {
        const double* row = bvh.values.data() + static_cast<size_t>(f) * bvh.n_channels;
        for (size_t j = 0; j < bvh.joints.size(); ++j) {
            if (kept[j] < 0) continue;
            const BVHJoint& joint = bvh.joints[j];
            double t[3]           = {joint.offset.x, joint.offset.y, joint.offset.z};
            motion::Quat q;
            for (size_t c = 0; c < joint.channels.size(); ++c) {
                const double v = row[joint.first_channel + c];
                const int axis = channel_axis(joint.channels[c]);
                if (is_position(joint.channels[c]))
                    t[axis] = replace ? v : t[axis] + v;
                else
                    q = motion::qmul(q, motion::axis_rotation(axis, v));
            }
            const size_t i        = local.index(f, kept[j]);
            local.translations[i] = {t[0], t[1], t[2]};
            local.rotations[i]    = motion::qnormalize(q);
        }
    }
    return local;
}

motion::JointPositions bvh_positions(const BVHFile& bvh, bool include_end_sites) {
    return motion::forward_kinematics(bvh_skeleton(bvh, include_end_sites),
                                      bvh_local_motion(bvh, include_end_sites))
        .positions;
}

}  // namespace phasefusion::io
