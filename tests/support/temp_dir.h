#pragma once

#include <filesystem>

namespace phasefusion::test {

// A fresh folder under the system temp dir, removed with everything in it on destruction.
class TempDir {
  public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&)            = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

// Number of entries in a folder (to check that failed commands leave nothing behind).
size_t count_entries(const std::filesystem::path& dir);

}  // namespace phasefusion::test
