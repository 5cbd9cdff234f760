#pragma once

#include <filesystem>
#include <string>

namespace phasefusion::test {

// A path under ../shared. Fails the current test (never skips) with a clear message when the
// folder or the file is missing, and returns the path anyway so callers can ASSERT on it.
std::filesystem::path shared_path(const std::string& relative);

// True when shared_path(relative) exists; use as ASSERT_TRUE(has_shared(...)) before reading.
bool has_shared(const std::string& relative);

}  // namespace phasefusion::test
