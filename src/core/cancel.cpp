#include "core/cancel.h"

#include <csignal>

#include "core/error.h"

namespace phasefusion {
namespace {

volatile std::sig_atomic_t g_cancelled = 0;

extern "C" void on_interrupt(int signal) {
    g_cancelled = 1;
    std::signal(signal, SIG_DFL);
}

}  // namespace

void install_interrupt_handler() {
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
}

bool cancel_requested() {
    return g_cancelled != 0;
}

void throw_if_cancelled() {
    if (g_cancelled) throw Error(ErrorKind::Cancelled, Where{}, "interrupted; nothing was written");
}

}  // namespace phasefusion
