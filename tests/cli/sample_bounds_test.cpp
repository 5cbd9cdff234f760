// Resource bounds of `sample` (issue 6): a motion request longer than the configured maximum
// (--frames, at most 100,000) is refused while the flags are parsed, before a model is read or
// anything allocated for the frames: one error line naming the flag, exit 2, no output file.
#include <gtest/gtest.h>

#include "cli_run.h"
#include "support/temp_dir.h"

namespace phasefusion::test {
namespace {

TEST(SampleBounds, FramesOverTheMaximumExit2BeforeLoadingAnything) {
    TempDir dir;
    for (const char* frames : {"100001", "1000000000", "99999999999999999999"}) {
        SCOPED_TRACE(frames);
        RunResult r = run({"sample", "--model", (dir / "no_model").string(), "--text", "a person walks",
                           "--frames", frames, "--out", (dir / "x.npy").string()});
        EXPECT_TRUE(is_input_error(r, {"--frames"}));
        EXPECT_TRUE(wrote_nothing(dir / "x.npy", dir.path()));
        // Refused before anything sized by the request exists: the process stays small.
        EXPECT_LT(r.max_rss_kb, 512 * 1024) << r.describe();
    }
}

}  // namespace
}  // namespace phasefusion::test
