#pragma once

// A stream's server-sent events as its reader receives them, in chunks of any size.
#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace phasefusion::test {

// Hands each whole event ("event: NAME\ndata: JSON\n\n", docs/serve.md) to on_event.
class SseEvents {
  public:
    using OnEvent = std::function<void(const std::string& name, const nlohmann::json& data)>;
    explicit SseEvents(OnEvent on_event) : on_event_(std::move(on_event)) {}

    void feed(const char* data, size_t n);

  private:
    OnEvent on_event_;
    std::string buffer_;
};

}  // namespace phasefusion::test
