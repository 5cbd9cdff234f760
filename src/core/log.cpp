#include "core/log.h"

#include <cstdio>
#include <mutex>

namespace phasefusion::log {
namespace {

Level g_level = Level::Info;
Sink g_sink;
std::mutex g_mutex;

const char* level_name(Level level) {
    switch (level) {
        case Level::Error:
            return "error";
        case Level::Warn:
            return "warning";
        case Level::Info:
            return "info";
        case Level::Debug:
            return "debug";
    }
    return "?";
}

}  // namespace

void set_level(Level level) {
    g_level = level;
}
Level level() {
    return g_level;
}
void set_sink(Sink sink) {
    g_sink = std::move(sink);
}

void write(Level lvl, std::string_view component, std::string_view message) {
    std::lock_guard lock(g_mutex);
    if (g_sink) {
        g_sink(lvl, component, message);
        return;
    }
    std::fprintf(stderr, "%.*s: %s: %.*s\n", static_cast<int>(component.size()), component.data(),
                 level_name(lvl), static_cast<int>(message.size()), message.data());
}

}  // namespace phasefusion::log
