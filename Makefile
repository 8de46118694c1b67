# tourgen — the Quick start of README.md. `make demo` and `make test` install the Debian
# packages the build needs when they are missing, configure, build, then run.
BUILD      ?= build/release
SAN_BUILD  ?= build/sanitize
JOBS       ?= $(shell nproc)
TOURGEN    := $(BUILD)/src/cli/tourgen
CMAKE_GEN  := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")

# The demo renders at 640 x 360 to finish in minutes on a 2-core machine without a GPU;
# `make demo DEMO_RENDER=` renders the tour's own 1280 x 720 (about 12 minutes here).
DEMO_RENDER ?= --size 640x360

.PHONY: demo test sanitize bench fuzz golden deps build clean

demo: build
	@$(TOURGEN) inspect models/factory.wrl
	@$(TOURGEN) run tours/factory-demo.yaml --out output/factory-demo $(DEMO_RENDER)
	@$(TOURGEN) plan tours/factory-demo.yaml --commands tours/factory-demo-drag.csv --out output/factory-demo-drag
	@$(TOURGEN) inspect output/factory-demo/tour.x3d --asset-root .
	@tools/diff/changed_machine_demo.sh $(TOURGEN) output/factory-demo output/factory-diff
	@$(TOURGEN) plan tours/factory-unknown-guide.yaml --out output/factory-unknown-guide
	@$(TOURGEN) run tours/factory-forklift.yaml --out output/factory-forklift --size 320x180
	@echo "a plant that moves (tours/factory-agv.yaml): robot arms swing, conveyor parts travel, the guide waits for a tugger"
	@$(TOURGEN) run tours/factory-agv.yaml --out output/factory-agv --size 320x180
	@echo "a 700 m x 700 m plant (tools/bench/make_plant.py): planned in seconds, its map tiled along the route (output/plant/map_tiles/)"
	@python3 tools/bench/make_plant.py build/demo-plant >/dev/null
	@$(TOURGEN) plan build/demo-plant/plant.yaml --out output/plant
	@echo "a camera that changes height (tours/hall-heights.yaml): over a row of low machines, under a conveyor"
	@$(TOURGEN) run tours/hall-heights.yaml --planner optimal --out output/hall-heights $(DEMO_RENDER)
	@python3 tools/hall/make_hall.py --demo --heights single --out build/demo-hall >/dev/null
	@$(TOURGEN) plan build/demo-hall/tours/hall-heights.yaml --planner optimal --out output/hall-heights-single
	@python3 tools/hall/preference_gap.py output/hall-heights tours/hall-heights.yaml
	@python3 tools/hall/preference_gap.py output/hall-heights-single build/demo-hall/tours/hall-heights.yaml
	@echo "tourgen serve: the interactive page, driven in chromium (screenshots in output/serve-demo/)"
	@/usr/bin/python3 tests/serve/browser_test.py $(TOURGEN) tours/factory-demo.yaml output/serve-demo
	@echo "Try it yourself: $(TOURGEN) serve, then open http://127.0.0.1:8080/"

test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# Second configuration with AddressSanitizer + UndefinedBehaviorSanitizer.
sanitize: deps
	@tools/build.sh $(SAN_BUILD) RelWithDebInfo -DTOURGEN_SANITIZE=ON -DTOURGEN_BUILD_BENCH=OFF
	@cd $(SAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tools/sanitize/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j$(JOBS)

# Refreshes the golden images of tests/golden/ from this build's renders: deliberate, never
# automatic (the golden test only compares). Review the new PNGs before committing them.
golden: build
	@cd $(BUILD) && TOURGEN_GOLDEN_UPDATE=1 tests/test_golden --gtest_filter='Golden.EveryScene*'
	@git status --short tests/golden

# Benchmarks (not part of `make test`); see docs/performance.md.
bench: build
	@$(BUILD)/bench/bench_load
	@$(BUILD)/bench/bench_animation
	@$(BUILD)/bench/bench_layout
	@$(BUILD)/bench/bench_guide
	@$(BUILD)/bench/bench_observer
	@$(BUILD)/bench/bench_render
	@$(BUILD)/bench/bench_diff
	@$(BUILD)/bench/bench_serve
	@$(BUILD)/bench/bench_heights
	@$(TOURGEN) bench paper
	@$(TOURGEN) bench online
	@tools/bench/plant.sh $(TOURGEN)

# Fuzz the tour parser, the model loader, the X3D front end, tourgen serve's message checks, the
# CSV readers, the render part reports and the tour's round trip (and, with FUZZ_TARGETS, the
# in-process VRML front end) with libFuzzer for FUZZ_SECONDS each; .ci/run runs the seven for 40 s.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= fuzz_tour fuzz_load_model fuzz_load_x3d fuzz_serve_message fuzz_csv fuzz_render_part fuzz_tour_roundtrip
fuzz: deps
	@tools/deps/install-debian.sh clang libclang-rt-14-dev
	@tools/fuzz/run.sh $(FUZZ_SECONDS) $(FUZZ_TARGETS)

deps:
	@tools/deps/install-debian.sh

build: deps
	@tools/build.sh $(BUILD) Release

clean:
	rm -rf build
