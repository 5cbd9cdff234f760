#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace phasefusion {

// JSON as users' files and requests must be: nested at most `max_depth` levels and each key of an
// object at most once. nlohmann keeps the last of repeated keys without a word (a "seconds" twice
// is more likely a copy-and-paste slip than a wish for the second value), and it parses without
// recursion but writes (dump) recursively, so 100,000 nested arrays in a value that an error
// message shows overflowed the stack. BadInput naming the path ("segments[0].mix[0][0]") for
// either, with `depth_hint` (what nests how deep legitimately) after the depth error; BadInput
// with an empty field for text that is not JSON at all.
nlohmann::json parse_strict_json(const std::string& text, const std::string& source, int max_depth,
                                 const std::string& depth_hint);

}  // namespace phasefusion
