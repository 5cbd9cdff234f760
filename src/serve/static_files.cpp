#include "serve/static_files.h"

#include <algorithm>
#include <map>

namespace phasefusion::serve {
namespace fs = std::filesystem;

StaticFiles::StaticFiles(fs::path root) {
    std::error_code ec;
    if (!root.empty() && fs::is_directory(root, ec)) root_ = fs::canonical(root, ec);
    if (ec) root_.clear();
}

std::optional<fs::path> StaticFiles::resolve(const std::string& request_path) const {
    if (root_.empty() || request_path.empty() || request_path[0] != '/') return std::nullopt;
    if (request_path.find('\0') != std::string::npos || request_path.find('\\') != std::string::npos)
        return std::nullopt;
    std::string rel = request_path.substr(1);
    if (rel.empty() || rel.back() == '/') rel += "index.html";
    const fs::path p = fs::path(rel);
    if (p.is_absolute()) return std::nullopt;
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(root_ / p, ec);
    if (ec) return std::nullopt;
    // Under the root: the root's components are a prefix of the file's.
    auto [r, f] = std::mismatch(root_.begin(), root_.end(), full.begin(), full.end());
    if (r != root_.end() || f == full.end()) return std::nullopt;
    if (!fs::is_regular_file(full, ec) || ec) return std::nullopt;
    return full;
}

std::string mime_type_of(const fs::path& file) {
    static const std::map<std::string, std::string> types = {{".html", "text/html; charset=utf-8"},
                                                             {".js", "text/javascript; charset=utf-8"},
                                                             {".mjs", "text/javascript; charset=utf-8"},
                                                             {".css", "text/css; charset=utf-8"},
                                                             {".json", "application/json"},
                                                             {".svg", "image/svg+xml"},
                                                             {".png", "image/png"},
                                                             {".ico", "image/x-icon"},
                                                             {".map", "application/json"},
                                                             {".txt", "text/plain; charset=utf-8"},
                                                             {".wasm", "application/wasm"},
                                                             {".bvh", "text/plain; charset=utf-8"}};
    const auto it                                         = types.find(file.extension().string());
    return it == types.end() ? "application/octet-stream" : it->second;
}

}  // namespace phasefusion::serve
