#pragma once

namespace phasefusion {

// Cooperative cancellation on SIGINT/SIGTERM: the first signal sets a flag that long loops poll
// through throw_if_cancelled() (an Error of kind Cancelled, so destructors remove temporaries and
// the CLI exits 130); a second signal gets the default action and ends the process at once.
void install_interrupt_handler();
bool cancel_requested();
void throw_if_cancelled();

}  // namespace phasefusion
