# Two entry points for a fresh machine (README.md): `make demo` and `make test`. Both install the
# Debian packages first (quick when present), then configure and build with CMake presets.
PRESET ?= release
SHARED ?= ../shared
DEMO   ?= build/demo

.PHONY: deps build test demo wasm wasm-build asan asan-suite tsan format clean default-model

deps:
	./scripts/install-deps.sh

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET)

# The release suite, then the same tests under ASan + UBSan (the asan preset: torch-free layers and
# the CLI without the PAE commands, in build-asan/). CI runs exactly this (.ci/run).
test: build
	$(MAKE) --no-print-directory wasm-build
	ctest --preset $(PRESET)
	$(MAKE) --no-print-directory asan-suite

# The main job: text in, motion out with the bundled model. Installs and builds only what
# generation needs: the torch-free phasefusion binary (no libtorch, no tests; the demo preset).
demo:
	./scripts/install-deps.sh --runtime
	cmake --preset demo
	cmake --build --preset demo
	./scripts/demo.sh $(DEMO)

# The viewer's static mode (docs/library.md, "In the browser"): generation and the C API in
# WebAssembly, with SIMD128 (build-wasm/) and without (build-wasm/nosimd/), written into build/web/wasm
# beside the viewer that `build` copies into build/web, with the model in build/web/models. Serve
# build/web from any static file server. `make test` builds it for the browser test (browser.static).
wasm: deps wasm-build

wasm-build:
	cmake --preset wasm
	cmake --build --preset wasm
	cmake --preset wasm-nosimd
	cmake --build --preset wasm-nosimd

asan: deps asan-suite

asan-suite:
	cmake --preset asan
	cmake --build --preset asan
	ctest --preset asan

# The server's threads (job queue, streams, registry, connection gate, ApiServer with faulty
# workers) under ThreadSanitizer, in build-tsan/. Not part of `make test` (docs/serve.md, "Testing").
tsan: deps
	cmake --preset tsan
	cmake --build --preset tsan
	ctest --preset tsan

format:
	./scripts/format.sh

# Retrain the bundled model from ../shared/data (hours; resumable): docs/default-model.md.
default-model: build
	./scripts/train-default-model.sh

clean:
	rm -rf build build-dev build-asan build-tsan build-wasm
