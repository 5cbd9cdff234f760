#include "io/label_tsv.h"

#include <algorithm>
#include <cctype>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/text_lines.h"

namespace phasefusion::io {
namespace {

std::vector<std::string> split_tabs(std::string_view line) {
    std::vector<std::string> out;
    size_t start = 0;
    while (true) {
        size_t tab = line.find('\t', start);
        out.emplace_back(
            line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
        if (tab == std::string_view::npos) break;
        start = tab + 1;
    }
    return out;
}

std::string trim(std::string s) {
    auto not_space = [](unsigned char c) { return !std::isspace(c); };
    s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
    s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
    return s;
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

}  // namespace

int LabelTable::value_index(std::string_view name) const {
    for (size_t i = 1; i < columns.size(); ++i)
        if (lower(columns[i]) == lower(std::string(name))) return static_cast<int>(i) - 1;
    return -1;
}

LabelTable parse_label_tsv(std::string_view text, const std::string& source) {
    LabelTable table;
    table.source   = source;
    long last_line = 0;
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM from spreadsheet exports
    for_each_line(text, [&](long line_no, std::string_view line) {
        last_line = line_no;
        if (line.find_first_not_of(" \t") == std::string_view::npos) return;
        if (line.front() == '#') return;
        std::vector<std::string> cells = split_tabs(line);
        for (auto& c : cells) c = trim(c);
        Where where{source, line_no, ""};
        if (table.columns.empty()) {
            PF_EXPECT_INPUT(cells.size() >= 2, where,
                            "the header needs a path column and at least one label column, separated by tabs "
                            "(found {} column{})",
                            cells.size(), cells.size() == 1 ? "" : "s");
            for (const auto& c : cells) PF_EXPECT_INPUT(!c.empty(), where, "empty column name in the header");
            table.columns = std::move(cells);
            return;
        }
        PF_EXPECT_INPUT(cells.size() == table.columns.size(), where,
                        "expected {} tab-separated columns as in the header, found {}", table.columns.size(),
                        cells.size());
        PF_EXPECT_INPUT(!cells[0].empty(), where, "empty path in the first column");
        LabelTable::Row row{line_no, cells[0], std::vector<std::string>(cells.begin() + 1, cells.end())};
        table.rows.push_back(std::move(row));
    });
    PF_EXPECT_INPUT(!table.columns.empty(), (Where{source, 0, ""}),
                    "empty labels file: expected a header line");
    PF_EXPECT_INPUT(!table.rows.empty(), (Where{source, last_line, ""}),
                    "the labels file has a header but no rows");
    return table;
}

LabelTable read_label_tsv(const std::filesystem::path& path) {
    return parse_label_tsv(read_file(path), path.string());
}

}  // namespace phasefusion::io
