# SPDX-License-Identifier: MIT
# Two commands do everything on a fresh Debian 12 machine:
#   make demo   install what is missing, build, run the main job on the bundled samples
#   make test   install what is missing, build, run the whole suite
# In CI (CI=true) warnings are errors and the suite runs a second time under
# AddressSanitizer + UndefinedBehaviorSanitizer.
BUILD     ?= build
ASAN_BUILD ?= build-asan
JOBS      ?= $(shell nproc)
WERROR    ?= $(if $(CI),ON,OFF)
# CI also compiles the benchmarks (never runs them): a bench that no longer
# builds is found at once (bench/ts_bench.cpp went unbuilt for a while).
BUILD_BENCH ?= $(if $(CI),ON,OFF)
CMAKE_ARGS ?=
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60

.PHONY: all deps configure build test test-no-shared test-asan demo bench fuzz fuzz-build fuzz-merge format clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSIGNTS_WERROR=$(WERROR) -DSIGNTS_BUILD_BENCH=$(BUILD_BENCH) $(CMAKE_ARGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The shared-data tests are listed at ctest time (gtest discovery) and the list
# depends on the data folder, so each run lists them anew.
FORGET_TEST_LISTS = find $(BUILD)/tests -name '*_tests.cmake' -delete 2>/dev/null || true

test: build
	@$(FORGET_TEST_LISTS)
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
ifneq ($(CI),)
	@$(MAKE) --no-print-directory test-no-shared
	@$(MAKE) --no-print-directory test-asan
endif

# The suite as a fresh clone with no ../shared beside it sees it: the data
# folder points at an empty directory, so shared-data tests must skip and
# sample-based ones must pass (tests/support/test_data.hpp).
test-no-shared: build
	@$(FORGET_TEST_LISTS)
	@empty=$$(mktemp -d) && echo "test-no-shared: SIGNTS_SHARED_DIR=$$empty" && \
	  SIGNTS_SHARED_DIR=$$empty ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS); \
	  rc=$$?; rmdir "$$empty"; $(FORGET_TEST_LISTS); exit $$rc

test-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug \
	  -DSIGNTS_WERROR=$(WERROR) -DSIGNTS_SANITIZE="address;undefined" -DSIGNTS_BUILD_PYTHON=OFF \
	  $(CMAKE_ARGS) >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -LE slow

# One line per step (deps, configure, build, each job) with its time; the full log,
# apt's and ninja's included, goes to out/demo/demo.log (scripts/demo.sh).
demo:
	@JOBS=$(JOBS) WERROR=$(WERROR) CMAKE_ARGS='$(CMAKE_ARGS)' bash scripts/demo.sh $(BUILD)

bench: deps
	@cmake -S . -B build-bench -G Ninja -DCMAKE_BUILD_TYPE=Release -DSIGNTS_BUILD_BENCH=ON >/dev/null
	@cmake --build build-bench -j $(JOBS)
	@bash scripts/bench.sh build-bench

# libFuzzer targets (clang, ASan + UBSan, _GLIBCXX_ASSERTIONS), FUZZ_SECONDS each, one
# at a time (docs/design/fuzzing.md). Only the libraries the targets need are built;
# -O1 and line tables only keep the sanitized build quick.
fuzz-build:
	@bash scripts/install-deps.sh --fuzz
	@cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Fuzz \
	  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only -fsanitize=fuzzer-no-link -D_GLIBCXX_ASSERTIONS" \
	  -DSIGNTS_SANITIZE="address;undefined" -DSIGNTS_BUILD_FUZZERS=ON -DSIGNTS_BUILD_TOOLS=OFF \
	  -DSIGNTS_SKIP_AREAS="report;render;live" -DSIGNTS_SKIP_TEST_AREAS="core;codec;ts;import;render;tools;live" \
	  $(CMAKE_ARGS) >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS)

fuzz: fuzz-build
	@FUZZ_SECONDS=$(FUZZ_SECONDS) bash scripts/fuzz.sh $(FUZZ_BUILD)

# Minimizes the committed corpus (libFuzzer -merge=1); regress-* and hostile-* files stay.
fuzz-merge: fuzz-build
	@bash scripts/fuzz.sh --merge $(FUZZ_BUILD)

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) build-bench $(FUZZ_BUILD)
