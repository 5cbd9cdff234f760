#include "core/config_json.h"

namespace phasefusion {

nlohmann::json parse_config_object(const std::string& text, const std::string& source) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e999
        throw Error(ErrorKind::BadInput, Where{source, 0, ""}, std::string("not valid JSON: ") + e.what());
    }
    PF_EXPECT_INPUT(j.is_object(), (Where{source, 0, ""}), "expected a JSON object");
    return j;
}

}  // namespace phasefusion
