#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace phasefusion::io {

// A labels table for `phasefusion import`: tab-separated, a header line, then one row per BVH
// file with its path (relative to the BVH folder) in the first column and label columns after it.
struct LabelTable {
    std::string source;                // file name, for messages
    std::vector<std::string> columns;  // header names; columns[0] is the path column
    struct Row {
        long line = 0;  // 1-based line in the file
        std::string path;
        std::vector<std::string> values;  // values[i] belongs to columns[i + 1]
    };
    std::vector<Row> rows;

    // Index into Row::values of a label column by (case-insensitive) name, or -1.
    int value_index(std::string_view name) const;
};

LabelTable parse_label_tsv(std::string_view text, const std::string& source);
LabelTable read_label_tsv(const std::filesystem::path& path);

}  // namespace phasefusion::io
