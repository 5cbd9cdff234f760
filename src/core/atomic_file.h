#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace phasefusion {

// Writes a file so that readers see either the old content or the whole new one: the bytes go to
// a temporary file in the same folder, which commit() fsyncs and renames over the target. A
// destroyed, uncommitted AtomicFile removes its temporary, so a failed run leaves nothing behind.
class AtomicFile {
  public:
    explicit AtomicFile(std::filesystem::path target);
    ~AtomicFile();
    AtomicFile(const AtomicFile&)            = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    void write(const void* data, size_t n_bytes);
    void write(std::string_view text) { write(text.data(), text.size()); }
    void commit();

    const std::filesystem::path& target() const { return target_; }

  private:
    std::filesystem::path target_;
    std::filesystem::path temp_;
    int fd_ = -1;
};

void write_file_atomic(const std::filesystem::path& target, std::string_view bytes);

// Reads a whole file; throws Io naming the path.
std::string read_file(const std::filesystem::path& path);

// A directory built under a temporary name beside its target and renamed into place by commit();
// without commit the temporary tree is removed. The target must not exist unless overwrite is set.
class AtomicDirectory {
  public:
    AtomicDirectory(std::filesystem::path target, bool overwrite);
    ~AtomicDirectory();
    AtomicDirectory(const AtomicDirectory&)            = delete;
    AtomicDirectory& operator=(const AtomicDirectory&) = delete;

    const std::filesystem::path& path() const { return temp_; }  // where to write meanwhile
    void commit();

  private:
    std::filesystem::path target_;
    std::filesystem::path temp_;
    bool overwrite_;
    bool committed_ = false;
};

}  // namespace phasefusion
