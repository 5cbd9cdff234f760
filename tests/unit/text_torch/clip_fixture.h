#pragma once

// The tiny CLIP archive that tests/fixtures/make_clip_fixture.py builds with Debian's
// python3-torch: clip_tiny.pt (OpenAI's structure, fp16 storage), expected.json (encode_text in
// fp32 for a few id rows), clip_bad_shape.pt and clip_missing_entry.pt.

#include <filesystem>

namespace phasefusion::test {

// The fixture folder, built at most once per version of the script (in the build tree, keyed by
// the script's bytes; concurrent test processes race safely by renaming a finished folder into
// place). Fails the current test, never skips, with the script's output when python3 or its
// torch module is missing; returns the path anyway so callers can ASSERT on it.
std::filesystem::path clip_fixture_dir();

}  // namespace phasefusion::test
