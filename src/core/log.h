#pragma once

#include <fmt/format.h>

#include <functional>
#include <string_view>

namespace phasefusion::log {

enum class Level { Error = 0, Warn = 1, Info = 2, Debug = 3 };

// Library code logs through here; the CLI prints to stderr and the server can install a sink that
// captures the lines. Not thread-safe to reconfigure while logging.
using Sink = std::function<void(Level, std::string_view component, std::string_view message)>;

void set_level(Level level);
Level level();
void set_sink(Sink sink);  // empty restores the stderr sink
void write(Level level, std::string_view component, std::string_view message);

template <typename... Args>
void info(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
    if (level() >= Level::Info) write(Level::Info, component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void warn(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
    if (level() >= Level::Warn) write(Level::Warn, component, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void debug(std::string_view component, fmt::format_string<Args...> f, Args&&... args) {
    if (level() >= Level::Debug) write(Level::Debug, component, fmt::format(f, std::forward<Args>(args)...));
}

}  // namespace phasefusion::log
