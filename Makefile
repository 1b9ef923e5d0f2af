# manikin: the two commands are `make demo` and `make test` (see README.md).
BUILD ?= build
JOBS  ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
MANIKIN = $(BUILD)/bin/manikin

.PHONY: all deps configure build demo test python-install tsan asan asan-ci fuzz fuzz-ci bench compare compare-hard studio clean

all: build

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job: the design paper's cases, planned and drawn, with a summary page.
demo: build
	bash scripts/demo.sh $(MANIKIN) out/demo

# The studio on the maintenance example (docs/studio.md); PORT=0 takes any free port.
PORT ?= 8421
studio: build
	$(MANIKIN) studio examples/maintenance/housing-male-p50.yaml --port $(PORT)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) python-install
	$(MAKE) tsan
	$(MAKE) asan-ci
	$(MAKE) fuzz-ci

# The Python package into the python3 first on PATH (pip, from the module in $(BUILD); docs/python.md):
# afterwards `python3 -c "import manikin"` works. CTest ran its tests on $(BUILD)/python already.
python-install: build
	bash scripts/python-install.sh $(BUILD)

# The multi-threaded tests (suites named Threads*) under ThreadSanitizer, in their own build:
# the library and the test programs that hold them. scripts/tsan.supp: what is not ours, and why
# ignore_noninstrumented_modules is on.
TSAN_BUILD ?= build-tsan
TSAN_TESTS = test_collision test_visibility test_parallel test_soo_planner test_studio test_mocap_stream
tsan: deps
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMANIKIN_TSAN=ON -DMANIKIN_BUILD_BENCH=OFF
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TESTS)
	set -e; for t in $(TSAN_TESTS); do \
	  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ignore_noninstrumented_modules=1 suppressions=$(CURDIR)/scripts/tsan.supp" \
	    $(TSAN_BUILD)/$$t --gtest_filter='Threads*'; \
	done

# AddressSanitizer and UndefinedBehaviorSanitizer, with clang, in their own build: the library,
# the tests, the CLI and the libFuzzer targets (docs/reliability.md). `make asan` runs the whole
# suite under them (the build about 20 min here, the run 3); `make test` runs asan-ci, the tests
# of every reader, the command line and the result folders. scripts/lsan.supp: leaks that are
# not ours; tests/sanitizer_skip.hpp: the few outcomes that depend on a time budget or on GCC.
ASAN_BUILD ?= build-asan
FUZZERS = fuzz_scenario fuzz_study fuzz_mapping fuzz_mesh fuzz_c3d fuzz_mocap_text fuzz_mocap_datagram fuzz_studio fuzz_ansur fuzz_opensim fuzz_urdf
ASAN_CI_TESTS = test_scenario test_hardening test_cli test_mesh_file test_c3d test_mocap_text test_retarget test_study test_urdf test_opensim
ASAN_ENV = ASAN_OPTIONS="detect_leaks=1 abort_on_error=0 strict_string_checks=1" \
  LSAN_OPTIONS="suppressions=$(CURDIR)/scripts/lsan.supp print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1"
asan-configure: deps
	CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMANIKIN_ASAN=ON -DMANIKIN_BUILD_BENCH=OFF
asan: asan-configure
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && $(ASAN_ENV) ctest --output-on-failure -j $(JOBS) -E browser_studio
asan-ci: asan-configure
	cmake --build $(ASAN_BUILD) -j $(JOBS) --target manikin_cli $(ASAN_CI_TESTS)
	set -e; for t in $(ASAN_CI_TESTS); do $(ASAN_ENV) $(ASAN_BUILD)/$$t --gtest_brief=1; done

# Every reader's libFuzzer target for FUZZ_SECONDS each (scripts/fuzz.sh; the counts go to
# docs/reliability.md); fuzz-ci is the short run of `make test`.
FUZZ_SECONDS ?= 300
fuzz: asan-configure
	cmake --build $(ASAN_BUILD) -j $(JOBS) --target manikin_cli $(FUZZERS)
	scripts/fuzz.sh $(ASAN_BUILD) $(FUZZ_SECONDS)
fuzz-ci:
	$(MAKE) fuzz FUZZ_SECONDS=30

bench: build
	$(BUILD)/bin/bench_kinematics
	$(BUILD)/bin/bench_collision
	$(BUILD)/bin/bench_mesh
	$(BUILD)/bin/bench_cad
	$(BUILD)/bin/bench_manikin
	$(BUILD)/bin/bench_visibility
	$(BUILD)/bin/bench_retarget
	$(BUILD)/bin/bench_mocap_stream

# The planner comparison on the examples, then on the hard scenes (bench/scenes/; about 5 min).
COMPARE_HARD = $(BUILD)/bin/compare_planners --scenes bench/scenes --runs 20 --out docs/hard-scenes.md

compare: build
	$(BUILD)/bin/compare_planners --out docs/planner-comparison.md
	$(COMPARE_HARD)

compare-hard: build
	$(COMPARE_HARD)

clean:
	rm -rf $(BUILD) $(TSAN_BUILD) out
