#pragma once

#include <filesystem>

namespace phasefusion::capi {

// The bundled model for a program that embeds the library: $PHASEFUSION_MODEL, else
// models/phasefusion-default.pfb found from where the library itself lies (installed:
// PREFIX/share/phasefusion/models; the build tree: the source tree's models/), else where the
// CLI looks (model::default_model_path). The host program's own path says nothing here.
std::filesystem::path default_model_file();

}  // namespace phasefusion::capi
