#include "data/dataset_texts.h"

#include <cmath>

#include "core/error.h"
#include "core/parse.h"
#include "core/text_lines.h"

namespace phasefusion::data {

std::vector<Caption> parse_texts(std::string_view content, const std::string& source) {
    std::vector<Caption> out;
    for_each_line(content, [&](long line_no, std::string_view line) {
        if (line.find_first_not_of(" \t") == std::string_view::npos) return;
        Where where{source, line_no, ""};
        std::vector<std::string_view> fields;
        size_t start = 0;
        while (true) {
            size_t hash = line.find('#', start);
            fields.push_back(
                line.substr(start, hash == std::string_view::npos ? std::string_view::npos : hash - start));
            if (hash == std::string_view::npos) break;
            start = hash + 1;
        }
        PF_EXPECT_INPUT(fields.size() == 4, where,
                        "expected 'caption#tokens#start#end' (4 fields separated by '#'), found {} field{}",
                        fields.size(), fields.size() == 1 ? "" : "s");
        Caption c;
        c.text = std::string(fields[0]);
        PF_EXPECT_INPUT(!c.text.empty(), where, "empty caption");
        std::string_view toks = fields[1];
        while (!toks.empty()) {
            size_t sp = toks.find(' ');
            auto t    = toks.substr(0, sp);
            if (!t.empty()) c.tokens.emplace_back(t);
            if (sp == std::string_view::npos) break;
            toks.remove_prefix(sp + 1);
        }
        double times[2];
        for (int k = 0; k < 2; ++k) {
            std::string_view f = fields[2 + k];
            while (!f.empty() && f.back() == ' ') f.remove_suffix(1);
            bool ok = try_parse_double(f, times[k]);
            PF_EXPECT_INPUT(ok, (Where{source, line_no, k == 0 ? "start" : "end"}),
                            "'{}' is not a number of seconds", f);
            if (std::isnan(times[k])) times[k] = 0.0;  // as HumanML3D's loader does
            PF_EXPECT_INPUT(std::isfinite(times[k]) && times[k] >= 0,
                            (Where{source, line_no, k == 0 ? "start" : "end"}),
                            "time must be a finite number of seconds >= 0, got {}", f);
        }
        c.start_seconds = times[0];
        c.end_seconds   = times[1];
        PF_EXPECT_INPUT(c.whole_clip() || c.end_seconds > c.start_seconds, where,
                        "end {} s is not after start {} s", c.end_seconds, c.start_seconds);
        out.push_back(std::move(c));
    });
    return out;
}

std::string format_texts(const std::vector<Caption>& captions) {
    std::string out;
    for (const auto& c : captions) {
        PF_CHECK(c.text.find('#') == std::string::npos && c.text.find('\n') == std::string::npos,
                 "caption contains '#' or a newline: {}", c.text);
        out += c.text + "#";
        for (size_t i = 0; i < c.tokens.size(); ++i) out += (i ? " " : "") + c.tokens[i];
        out += fmt::format("#{:.1f}#{:.1f}\n", c.start_seconds, c.end_seconds);
    }
    return out;
}

}  // namespace phasefusion::data
