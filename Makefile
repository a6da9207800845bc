# The four commands a user needs (DESIGN §6.4). Everything else is CMake.
BUILD   := build/release
JOBS    ?= 2
LAMINA  := $(BUILD)/lamina

# `make check` builds the Debug+ASan/UBSan preset (build/debug, -O1) and runs every test
# labelled fast under it, except the long ones (whole runs, resume, Blender) that the debug
# test preset in CMakePresets.json names: they run 10-40x slower there, and `make test`
# runs them already. .ci/run calls it after `make test`. On this 2-core machine the build
# takes about 21 min and the tests about 5 min. CHECK_TARGETS and CHECK_FILTER (ctest -R/-E)
# narrow it, e.g. make check CHECK_TARGETS=test_mesh CHECK_FILTER="-R '^mesh\.'"
CHECK_TARGETS ?= all
CHECK_FILTER  ?=

.PHONY: run test build bench gallery deps configure check clean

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

check: deps
	@cmake --preset debug >/dev/null
	@cmake --build --preset debug -j $(JOBS) --target $(CHECK_TARGETS)
	ctest --preset debug -j $(JOBS) --timeout 600 $(CHECK_FILTER)

# The benchmarks, then the Figure 3/4 comparison (an adaptive and a dense run of
# scenes/refinement_comparison.json, about 11 min; out/refinement_comparison/figure4.png).
bench: build
	$(BUILD)/bench/lamina_bench
	scripts/refinement-comparison --threads $(JOBS)

# Run the paper's examples and write docs/gallery/ (stills, time plots) and docs/results.md;
# videos and run folders go to out/gallery/. About 14 min on this 2-core machine, 11 of them
# the refinement comparison.
gallery: build
	scripts/gallery --threads $(JOBS)

clean:
	rm -rf build
