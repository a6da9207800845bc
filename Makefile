# The four commands a user needs (DESIGN §6.4). Everything else is CMake.
BUILD   := build/release
JOBS    ?= 2
LAMINA  := $(BUILD)/lamina

.PHONY: run test build bench deps configure check clean

deps:
	@scripts/install-deps

configure: deps
	@cmake --preset release >/dev/null

build: configure
	@cmake --build --preset release -j $(JOBS)

# Simulate the default scene into out/default and render its preview video.
run: build
	$(LAMINA) run scenes/default.json -o out/default --force
	$(LAMINA) render out/default --mp4 out/default/preview.mp4
	@echo "preview: out/default/preview.mp4 (frames in out/default/render/)"

# The whole test suite (the command CI runs).
test: build
	cd $(BUILD) && ctest -j $(JOBS) --output-on-failure --timeout 600

bench: build
	$(BUILD)/bench/lamina_bench

clean:
	rm -rf build
