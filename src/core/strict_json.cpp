#include "core/strict_json.h"

#include <fmt/format.h>

#include <set>
#include <vector>

#include "core/error.h"

namespace phasefusion {
using nlohmann::json;

nlohmann::json parse_strict_json(const std::string& text, const std::string& source, int max_depth,
                                 const std::string& depth_hint) {
    struct Frame {
        bool is_array = false;
        size_t index  = 0;  // arrays: the element being read
        std::string key;    // objects: the key being read
        std::set<std::string> keys;
    };
    std::vector<Frame> stack;
    auto finish_element = [&] {
        if (!stack.empty() && stack.back().is_array) ++stack.back().index;
    };
    auto path_of_stack = [&] {
        std::string path;
        for (const Frame& f : stack)
            path = f.is_array ? fmt::format("{}[{}]", path, f.index)
                              : (path.empty() ? f.key : path + "." + f.key);
        return path;
    };
    auto check_depth = [&] {
        PF_EXPECT_INPUT(stack.size() < static_cast<size_t>(max_depth), (Where{source, 0, path_of_stack()}),
                        "nested deeper than {} levels; {}", max_depth, depth_hint);
    };
    auto callback = [&](int /*depth*/, json::parse_event_t event, json& parsed) {
        switch (event) {
            case json::parse_event_t::object_start:
                check_depth();
                stack.push_back(Frame{});
                break;
            case json::parse_event_t::array_start:
                check_depth();
                stack.push_back(Frame{true, 0, {}, {}});
                break;
            case json::parse_event_t::key: {
                Frame& top = stack.back();
                top.key    = parsed.get<std::string>();
                if (!top.keys.insert(top.key).second)
                    PF_FAIL_INPUT((Where{source, 0, path_of_stack()}),
                                  "repeated key; each key may appear once");
                break;
            }
            case json::parse_event_t::object_end:
            case json::parse_event_t::array_end:
                stack.pop_back();
                finish_element();
                break;
            case json::parse_event_t::value:
                finish_element();
                break;
        }
        return true;
    };
    try {
        return json::parse(text, callback);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
        PF_FAIL_INPUT((Where{source, 0, ""}), "not valid JSON: {}", e.what());
    }
}

}  // namespace phasefusion
