// Resource bounds of `tokenize` (issue 6). The library refuses captions over
// ClipTokenizer::kMaxTextBytes (1 MiB; tests/unit/text/prompt_bounds_test.cpp feeds it 10 MB), but
// a command-line argument never gets that far: Linux caps one argv string at 128 KiB
// (MAX_ARG_STRLEN), so a 10 MB --text fails in execve before phasefusion runs. What the CLI can
// receive, the longest argument the kernel passes, is tokenized to CLIP's 77 ids in bounded memory.
#include <gtest/gtest.h>

#include <sstream>

#include "cli_run.h"
#include "support/shared_data.h"

namespace phasefusion::test {
namespace {

TEST(TokenizeBounds, TheLongestArgumentTheKernelPassesGives77IdsInBoundedMemory) {
    std::string text;
    while (text.size() + 6 < 128 * 1024 - 1) text += "walks ";
    RunResult r = run({"tokenize", "--vocab", shared_path("data/clip/bpe_simple_vocab_16e6.txt.gz").string(),
                       "--text", text});
    ASSERT_EQ(r.exit_code, 0) << r.describe().substr(0, 2000);
    std::istringstream ids(r.out);
    int n = 0, id = 0, last = 0;
    while (ids >> id) {
        last = id;
        ++n;
    }
    EXPECT_EQ(n, 77);
    EXPECT_EQ(last, 49407);  // <|endoftext|>
    EXPECT_LT(r.max_rss_kb, 512 * 1024);
}

}  // namespace
}  // namespace phasefusion::test
