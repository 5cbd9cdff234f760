// data::parse_texts (HumanML3D texts/ID.txt), with a text/token round trip through format_texts.

#include <cstddef>
#include <cstdint>

#include "data/dataset_texts.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace phasefusion;
    return fuzz::run_one([&] {
        std::vector<data::Caption> captions = data::parse_texts(fuzz::as_text(data, size), "fuzz.txt");
        // format_texts writes times with one decimal, so only captions and tokens must survive; a
        // re-parse may still refuse rounded times (start 0.12, end 0.14), which is not checked here.
        std::string text = data::format_texts(captions);
        std::vector<data::Caption> again;
        try {
            again = data::parse_texts(text, "fuzz.txt (formatted)");
        } catch (const Error& e) {
            if (e.kind() == ErrorKind::Internal) throw;
            return;
        }
        if (again.size() != captions.size()) fuzz::fail("format_texts round trip: caption count");
        for (size_t i = 0; i < captions.size(); ++i)
            if (again[i].text != captions[i].text || again[i].tokens != captions[i].tokens)
                fuzz::fail("format_texts round trip: caption text or tokens");
    });
}
