// Resource bounds (issue 6): a 10 MB prompt is refused with a clear error (BadInput, field "text",
// its size and the limit) before any clean-up or BPE work, so memory stays at the prompt itself.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <string>

#include "core/error.h"
#include "support/shared_data.h"
#include "text/clip_tokenizer.h"

namespace phasefusion::text {
namespace {

long peak_rss_kb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss;
}

TEST(PromptBounds, TenMegabytePromptIsRefusedInBoundedMemory) {
    const auto tokenizer =
        ClipTokenizer::from_file(test::shared_path("data/clip/bpe_simple_vocab_16e6.txt.gz"));
    std::string prompt;
    prompt.reserve(10u << 20);
    while (prompt.size() + 6 <= (10u << 20)) prompt += "walks ";
    prompt.resize(10u << 20, 'a');
    const long before = peak_rss_kb();
    try {
        tokenizer.tokenize(prompt);
        FAIL() << "a 10 MB prompt was tokenized";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(e.where().field, "text");
        EXPECT_NE(std::string(e.what()).find("10485760 bytes"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(std::to_string(ClipTokenizer::kMaxTextBytes)), std::string::npos)
            << e.what();
    }
    // No copy, cleaned version or token list of the prompt was made: the peak grew by < 10 MB.
    EXPECT_LT(peak_rss_kb() - before, 10 * 1024);
}

}  // namespace
}  // namespace phasefusion::text
