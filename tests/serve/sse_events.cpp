#include "serve/sse_events.h"

namespace phasefusion::test {

void SseEvents::feed(const char* data, size_t n) {
    buffer_.append(data, n);
    size_t pos;
    while ((pos = buffer_.find("\n\n")) != std::string::npos) {
        const std::string ev = buffer_.substr(0, pos);
        buffer_.erase(0, pos + 2);
        const auto nl = ev.find('\n');
        on_event_(ev.substr(7, nl - 7), nlohmann::json::parse(ev.substr(nl + 7)));
    }
}

}  // namespace phasefusion::test
