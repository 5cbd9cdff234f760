#pragma once

// Strict reading of the JSON config files (train-pae, train-diffusion): a config is one JSON
// object; every field has one JSON type; an unknown key is an error naming it, so a typo never
// silently trains with a default.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.h"

namespace phasefusion {

// The text as a JSON object; BadInput naming `source` otherwise.
nlohmann::json parse_config_object(const std::string& text, const std::string& source);

// Whether `v` may be stored in a field of type T: bool from true/false, strings from strings,
// integers only from integer literals in T's range (nlohmann keeps 1e10 or a 40-digit literal as
// a float, and converting that to int is undefined behaviour: found by fuzz_config), floating
// point from finite numbers.
template <class T>
bool json_fits(const nlohmann::json& v) {
    if constexpr (std::is_same_v<T, bool>) {
        return v.is_boolean();
    } else if constexpr (std::is_same_v<T, std::string>) {
        return v.is_string();
    } else if constexpr (std::is_integral_v<T>) {
        // std::cmp_*: a plain comparison of -1 with an unsigned T's limits converts -1 to its max.
        if (v.is_number_unsigned())
            return std::cmp_less_equal(v.get<unsigned long long>(), std::numeric_limits<T>::max());
        return v.is_number_integer() &&
               std::cmp_greater_equal(v.get<long long>(), std::numeric_limits<T>::min()) &&
               std::cmp_less_equal(v.get<long long>(), std::numeric_limits<T>::max());
    } else {
        return v.is_number() && std::isfinite(v.get<double>());
    }
}

// Reads every field that `visit(config, fn)` names (fn(key, field&)) from `j`. Keys in
// `other_keys` are the caller's to read (enums spelled as strings); any other key is an error.
template <class Config, class Visit>
void read_config_fields(const nlohmann::json& j, Config& config, Visit&& visit,
                        std::initializer_list<std::string_view> other_keys, const std::string& source) {
    std::vector<std::string> known(other_keys.begin(), other_keys.end());
    visit(config, [&](const char* key, auto& value) {
        known.emplace_back(key);
        if (!j.contains(key)) return;
        using T                 = std::decay_t<decltype(value)>;
        const nlohmann::json& v = j.at(key);
        PF_EXPECT_INPUT(json_fits<T>(v), (Where{source, 0, key}), "wrong type or out of range: {}", v.dump());
        value = v.get<T>();
    });
    for (const auto& [key, _] : j.items())
        PF_EXPECT_INPUT(std::find(known.begin(), known.end(), key) != known.end(), (Where{source, 0, key}),
                        "unknown config key");
}

}  // namespace phasefusion
