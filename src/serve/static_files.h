#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace phasefusion::serve {

// The viewer's files under one folder. A request path maps to a file only when, with every
// symbolic link and ".." resolved, it lies under the folder and is a regular file: no request can
// read outside it.
class StaticFiles {
  public:
    explicit StaticFiles(std::filesystem::path root);  // need not exist
    bool available() const { return !root_.empty(); }
    // "/" is index.html. Unset when there is no such file under the root.
    std::optional<std::filesystem::path> resolve(const std::string& request_path) const;

  private:
    std::filesystem::path root_;  // canonical; empty when the folder does not exist
};

// By extension, for the viewer's kinds of file; application/octet-stream otherwise.
std::string mime_type_of(const std::filesystem::path& file);

}  // namespace phasefusion::serve
