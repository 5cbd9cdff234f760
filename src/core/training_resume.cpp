#include "core/training_resume.h"

#include <cmath>
#include <string>

#include "core/atomic_file.h"

namespace phasefusion {
namespace fs = std::filesystem;

bool same_training(nlohmann::json now, nlohmann::json then) {
    for (std::string_view key : kResumableFields) {
        now.erase(std::string(key));
        then.erase(std::string(key));
    }
    return now == then;
}

void remove_stale_temporaries(const fs::path& dir, std::initializer_list<std::string_view> own_files) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        for (std::string_view own : own_files)
            if (name.rfind("." + std::string(own) + ".tmp-", 0) == 0) fs::remove(e.path(), ec);
    }
}

void write_jsonl_atomic(const fs::path& path, const nlohmann::json& lines) {
    std::string text;
    for (const auto& line : lines) text += line.dump() + "\n";
    write_file_atomic(path, text);
}

double cosine_decay(double lr_max, double lr_min, int step, int steps) {
    const double u = std::min(1.0, static_cast<double>(step) / std::max(1, steps));
    return lr_min + 0.5 * (lr_max - lr_min) * (1 + std::cos(M_PI * u));
}

}  // namespace phasefusion
