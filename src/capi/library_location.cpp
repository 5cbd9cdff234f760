#include "capi/library_location.h"

#include <cstdlib>

#include "model/model_file.h"

#if defined(__linux__)
#include <dlfcn.h>
#endif

namespace phasefusion::capi {
namespace fs = std::filesystem;

namespace {

fs::path this_library_dir() {
#if defined(__linux__)
    Dl_info info{};
    if (dladdr(reinterpret_cast<const void*>(&default_model_file), &info) && info.dli_fname) {
        std::error_code ec;
        const fs::path p = fs::canonical(info.dli_fname, ec);
        if (!ec) return p.parent_path();
    }
#endif
    return {};
}

}  // namespace

fs::path default_model_file() {
    if (const char* env = std::getenv("PHASEFUSION_MODEL"); env && *env) return env;
    const char* kFile = "phasefusion-default.pfb";
    if (const fs::path dir = this_library_dir(); !dir.empty()) {
        for (const fs::path& d : {dir.parent_path() / "share" / "phasefusion" / "models",
                                  dir.parent_path() / "models", dir / "models"}) {
            std::error_code ec;
            if (fs::exists(d / kFile, ec)) return d / kFile;
        }
    }
    return model::default_model_path();
}

}  // namespace phasefusion::capi
