#include "support/shared_data.h"

#include <gtest/gtest.h>

namespace phasefusion::test {

std::filesystem::path shared_path(const std::string& relative) {
    std::filesystem::path path = std::filesystem::path(PF_SHARED_DIR) / relative;
    if (!std::filesystem::exists(path)) {
        ADD_FAILURE() << "missing shared test data: " << path
                      << " (the tests read ../shared beside the repository; check it is there and readable)";
    }
    return path;
}

bool has_shared(const std::string& relative) {
    return std::filesystem::exists(shared_path(relative));
}

}  // namespace phasefusion::test
