# Two entry points for a fresh machine (README.md): `make demo` and `make test`. Both install the
# Debian packages first (quick when present), then configure and build with CMake presets.
PRESET ?= release
SHARED ?= ../shared
DEMO   ?= build/demo

.PHONY: deps build test demo asan format clean

deps:
	./scripts/install-deps.sh

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET)

test: build
	ctest --preset $(PRESET)

# The main job until a model exists: import real mocap, write features, joints and a BVH back.
demo: build
	./scripts/demo.sh $(SHARED) $(DEMO)

asan: deps
	cmake --preset asan
	cmake --build --preset asan
	ctest --preset asan

format:
	./scripts/format.sh

clean:
	rm -rf build build-dev build-asan
