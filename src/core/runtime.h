#pragma once

namespace phasefusion {

// Called first thing in main: makes sure OpenMP and BLAS see OMP_WAIT_POLICY=PASSIVE and a thread
// count (default: all cores) before any library initialises its pool. Both are read once at load
// time, so when they are missing the process sets them and re-executes itself (/proc/self/exe).
// PHASEFUSION_NO_REEXEC=1 disables the re-exec (for debuggers).
void ensure_runtime_environment(int argc, char** argv);

// Sets OMP_WAIT_POLICY and OMP_NUM_THREADS where missing, for a program this process starts (the
// front end does this before handing a training command to phasefusion-torch, which then needs no
// re-exec); true when it set either.
bool set_runtime_environment();

// The thread count chosen for this process (PHASEFUSION_THREADS, else OMP_NUM_THREADS, else cores).
int runtime_threads();

}  // namespace phasefusion
