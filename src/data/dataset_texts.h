#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace phasefusion::data {

// One line of a HumanML3D texts/ID.txt file: caption#tok/POS tok/POS ...#start#end. Start and end
// are seconds into the clip; 0#0 (or NaN, which HumanML3D's loader reads as 0) means the whole clip.
struct Caption {
    std::string text;
    std::vector<std::string> tokens;  // "word/POS"
    double start_seconds = 0.0;
    double end_seconds   = 0.0;

    bool whole_clip() const { return start_seconds == 0.0 && end_seconds == 0.0; }
};

// Parses a whole texts file; errors name source:line. Blank lines are skipped.
std::vector<Caption> parse_texts(std::string_view content, const std::string& source);
std::string format_texts(const std::vector<Caption>& captions);

}  // namespace phasefusion::data
