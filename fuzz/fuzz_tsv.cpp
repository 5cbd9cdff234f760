// io::parse_label_tsv (the labels table of `phasefusion import`).

#include <cstddef>
#include <cstdint>

#include "fuzz_common.h"
#include "io/label_tsv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        io::LabelTable t = io::parse_label_tsv(fuzz::as_text(data, size), "fuzz.tsv");
        if (t.columns.size() < 2 || t.rows.empty()) fuzz::fail("table without label columns or rows");
        for (const auto& row : t.rows)
            if (row.values.size() + 1 != t.columns.size()) fuzz::fail("row width != header width");
        for (size_t c = 1; c < t.columns.size(); ++c)
            if (t.value_index(t.columns[c]) < 0) fuzz::fail("value_index misses a header column");
    });
}
