#!/usr/bin/env bash
# Runs every saved reproducer in fuzz/regressions/<target>/ once through build/fuzz/fuzz_<target>.
# Exit status 1 when any still crashes.
#
#   fuzz/run_regressions.sh [BUILD_DIR]        default: build-fuzz beside fuzz/
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$(dirname "$here")/build-fuzz}
status=0
for dir in "$here"/regressions/*/; do
    [[ -d $dir ]] || continue
    target=$(basename "$dir")
    exe=$build/fuzz/fuzz_$target
    [[ -x $exe ]] || { echo "missing $exe (build the fuzz target)" >&2; status=1; continue; }
    for f in "$dir"*; do
        [[ -f $f && $(basename "$f") != README.md ]] || continue
        if "$exe" -runs=1 "$f" > /dev/null 2>&1; then
            echo "pass  $target/$(basename "$f")"
        else
            echo "FAIL  $target/$(basename "$f")"
            status=1
        fi
    done
done
exit $status
