#!/usr/bin/env bash
# cmake --install into a temporary prefix, then docs/examples/generate_walk.c built against the
# installed files only (pkg-config; find_package(PhaseFusion), shared and static) and run with the
# installed model: each must write the same joints as the build tree's library.
set -euo pipefail
build=$1 example=$2 consumer=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
prefix=$tmp/prefix
test -f "$prefix/include/phasefusion.h"
test -f "$prefix/share/phasefusion/models/phasefusion-default.pfb"
libdir=$(dirname "$(find "$prefix" -name 'libphasefusion.so.0' | head -1)")

# 1. pkg-config, as the docs show it.
PKG_CONFIG_PATH=$libdir/pkgconfig cc -std=c99 -Wall -Wextra -pedantic-errors -Werror "$example" \
    $(PKG_CONFIG_PATH=$libdir/pkgconfig pkg-config --cflags --libs phasefusion) -o "$tmp/walk_pkgconfig"
# 2 and 3. find_package(PhaseFusion) in a project of its own.
cmake -S "$consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" -DPF_EXAMPLE="$example" \
    > "$tmp/consumer.log"
cmake --build "$tmp/consumer" >> "$tmp/consumer.log"

# The installed library finds the installed model (pf_model_load(NULL)), not the source tree's.
env -u PHASEFUSION_MODEL LD_LIBRARY_PATH="$libdir" "$tmp/walk_pkgconfig" "$tmp/pkgconfig.json" > "$tmp/out1" 2> /dev/null
env -u PHASEFUSION_MODEL LD_LIBRARY_PATH="$libdir" "$tmp/consumer/walk_shared" "$tmp/shared.json" > /dev/null 2>&1
# A static program has no library file to look beside: it names the model (docs/library.md).
"$tmp/consumer/walk_static" "$tmp/static.json" "$prefix/share/phasefusion/models/phasefusion-default.pfb" \
    > /dev/null 2>&1
if ldd "$tmp/consumer/walk_static" | grep -q libphasefusion; then
    echo "walk_static links libphasefusion.so: it should hold the static archive" >&2
    exit 1
fi
grep -q "200 frames at 20 fps" "$tmp/out1"
python3 - "$tmp" "$prefix" << 'PY'
import json, sys
tmp, prefix = sys.argv[1], sys.argv[2]
runs = [json.load(open(f"{tmp}/{n}.json")) for n in ("pkgconfig", "shared", "static")]
for name, m in zip(("pkgconfig", "shared", "static"), runs):
    assert m["provenance"]["model"]["file"].startswith(prefix), (name, m["provenance"]["model"]["file"])
    assert len(m["joints"]) == 200, name
    worst = max(abs(a - b) for fa, fb in zip(m["joints"], runs[0]["joints"])
                for ja, jb in zip(fa, fb) for a, b in zip(ja, jb))
    assert worst <= 1e-6, (name, worst)
print("installed example: pkg-config, find_package shared and static agree; model from", prefix)
PY
