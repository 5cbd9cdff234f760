#include "io/label_tsv.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/shared_data.h"

namespace phasefusion::io {
namespace {

TEST(LabelTsv, ParsesHeaderRowsBomAndCrlf) {
    auto t = parse_label_tsv(
        "\xEF\xBB\xBFpath\tcontent\tstyle\r\n\r\na.bvh\twalk\tnormal\r\n# note\nb.bvh\trun\t\n",
        "labels.tsv");
    EXPECT_EQ(t.columns, (std::vector<std::string>{"path", "content", "style"}));
    ASSERT_EQ(t.rows.size(), 2u);
    EXPECT_EQ(t.rows[0].line, 3);
    EXPECT_EQ(t.rows[1].values, (std::vector<std::string>{"run", ""}));
    EXPECT_EQ(t.value_index("STYLE"), 1);
    EXPECT_EQ(t.value_index("take"), -1);
}

TEST(LabelTsv, ReadsTheSharedLabelFiles) {
    auto bandai = read_label_tsv(test::shared_path("data/bandai/dataset-2/index.tsv"));
    EXPECT_EQ(bandai.rows.size(), 490u);
    EXPECT_GE(bandai.value_index("content"), 0);
    auto cmu = read_label_tsv(test::shared_path("data/cmu/labels.tsv"));
    EXPECT_EQ(cmu.rows.size(), 26u);
    EXPECT_EQ(cmu.rows[1].values[0], "walk");
}

TEST(LabelTsv, ErrorsNameFileAndLine) {
    try {
        parse_label_tsv("path\tlabel\na.bvh\twalk\nb.bvh\n", "l.tsv");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.where().file, "l.tsv");
        EXPECT_EQ(e.where().line, 3);
    }
    EXPECT_THROW(parse_label_tsv("path only\n", "l.tsv"), Error);
    EXPECT_THROW(parse_label_tsv("path\tlabel\n", "l.tsv"), Error);
    EXPECT_THROW(parse_label_tsv("path\tlabel\n\twalk\n", "l.tsv"), Error);
}

}  // namespace
}  // namespace phasefusion::io
