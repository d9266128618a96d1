# The two front doors: `make demo` and `make test`. Both install the Debian packages first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build demo test trade clean

deps:
	bash deploy/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The demo builds only the two programs it runs (and the image module they load); make test
# builds the rest: tests and benchmarks are most of the build.
demo: configure
	cmake --build $(BUILD) -j $(JOBS) --target rayfarm rayfarm-worker
	mkdir -p out
	$(BUILD)/bin/rayfarm render scenes/showcase.sdl -o out/showcase.png --workers 2
	@echo "wrote out/showcase.png"

# Every test, then a few seconds of each fuzzer on its committed corpus (a crash fails).
test: build fuzz-build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600
	cd $(FUZZ_BUILD) && FUZZ_SECONDS=$(FUZZ_SMOKE_SECONDS) ctest -L fuzz --output-on-failure \
	    -j $(JOBS) --timeout 600

# Fuzzing (tests/fuzz/): libFuzzer targets under ASan and UBSan, built with clang-14 in a build
# folder of their own; only the libraries they fuzz are built. `make fuzz` runs each target
# for FUZZ_SECONDS, one after another; what they find stays in $(FUZZ_BUILD)/tests/fuzz/.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 3
SANITIZER_CXX ?= clang++-14
.PHONY: fuzz fuzz-build tsan
fuzz-build: deps
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	    -DCMAKE_CXX_COMPILER=$(SANITIZER_CXX) -DRAYFARM_SANITIZE=address,undefined \
	    -DRAYFARM_FUZZ=ON $(CMAKE_FLAGS)
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target rayfarm_fuzzers

fuzz: fuzz-build
	cd $(FUZZ_BUILD) && FUZZ_SECONDS=$(FUZZ_SECONDS) ctest -L fuzz --output-on-failure -V \
	    --timeout $$(( $(FUZZ_SECONDS) + 600 ))

# ThreadSanitizer (tests/tsan/README.md): every test binary that starts threads, or starts the
# worker, which is built instrumented too (the tests run $(TSAN_BUILD)/bin/rayfarm-worker), in a
# build folder of its own. libzmq and libsodium are not instrumented, so what TSan cannot see of
# them is suppressed, and nothing else (tests/tsan/libzmq.supp). A report stops the process
# that found it; reports go to $(TSAN_BUILD)/tsan-reports/, whichever process wrote them (a
# worker's stderr is often a test's file), and any report fails the target. Not part of make
# test: the build and the run take tens of minutes on 2 cores.
TSAN_BUILD ?= build-tsan
TSAN_TESTS ?= util_test render_test scene_test net_test worker_test coordinator_test \
              journal_test service_test api_test farm_integration_test farm_service_test \
              security_test
TSAN_REPORTS = $(abspath $(TSAN_BUILD))/tsan-reports
tsan: deps
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	    -DCMAKE_CXX_COMPILER=$(SANITIZER_CXX) -DRAYFARM_SANITIZE=thread $(CMAKE_FLAGS)
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TESTS) rayfarm-worker
	rm -rf $(TSAN_REPORTS) && mkdir -p $(TSAN_REPORTS)
	export TSAN_OPTIONS="suppressions=$(CURDIR)/tests/tsan/libzmq.supp halt_on_error=1 \
	    exitcode=66 second_deadlock_stack=1 log_path=$(TSAN_REPORTS)/report"; \
	failed=""; \
	for t in $(TSAN_TESTS); do \
	    echo "== $$t"; start=$$(date +%s); \
	    $(TSAN_BUILD)/tests/$$t || failed="$$failed $$t"; \
	    if ls $(TSAN_REPORTS)/report.* > /dev/null 2>&1; then \
	        cat $(TSAN_REPORTS)/report.*; mkdir -p $(TSAN_REPORTS)/$$t; \
	        mv $(TSAN_REPORTS)/report.* $(TSAN_REPORTS)/$$t/; failed="$$failed $$t(reports)"; \
	    fi; \
	    echo "== $$t: $$(( $$(date +%s) - start )) s"; \
	done; \
	[ -z "$$failed" ] || { echo "make tsan failed:$$failed"; exit 1; }

# clang-tidy over every non-test source of ours, with the checks of .clang-tidy; fails on a
# warning. Slow (minutes on 2 cores), so not part of make test.
# Its own build folder, without unity builds: compile_commands.json must name every file.
TIDY_BUILD ?= build-tidy
.PHONY: tidy
tidy: deps
	cmake -S . -B $(TIDY_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAYFARM_UNITY_BUILD=OFF \
	    $(CMAKE_FLAGS)
	cmake --build $(TIDY_BUILD) -j $(JOBS) --target rayfarm_proto
	git ls-files '*.cpp' | grep -v '_test\.cpp$$' | grep -v '^tests/' | \
	    xargs run-clang-tidy-14 -quiet -p $(TIDY_BUILD) -j $(JOBS)

# The speed-accuracy trade (docs/trade.md): the showcase, then one scene per feature. Writes
# out/trade/<scene>.csv and .png; the references are cached there. Exit 3 (no setting reaches
# the target PSNR) is a finding, not a failure.
TRADE_FLAGS ?= --width 240 --height 180 --budget 180 --target-psnr 40
trade: build
	mkdir -p out/trade
	for s in scenes/showcase.sdl scenes/trade/soft_shadows.sdl scenes/trade/gloss.sdl \
	         scenes/trade/translucency.sdl; do \
	    $(BUILD)/bin/rayfarm trade $$s --out out/trade $(TRADE_FLAGS); rc=$$?; \
	    [ $$rc -eq 0 ] || [ $$rc -eq 1 ] || exit $$rc; \
	done

clean:
	rm -rf $(BUILD) out

# Farm overhead and scaling on this machine (bench/farm.sh): single process vs local farm,
# medians of alternating repeats, wire bytes per pixel; fails unless the images are identical.
REPEATS ?= 3
.PHONY: bench-farm
bench-farm: build
	REPEATS=$(REPEATS) BUILD=$(BUILD) bash bench/farm.sh

# The coordinator's peak memory on an 8K farm render (bench/coordinator_memory.py): the VmHWM
# of the coordinator process alone, over the float RGB frame (issue 16: at most 2x).
# MEMORY_FLAGS passes options, e.g. MEMORY_FLAGS="--spp 2 --format exr".
MEMORY_FLAGS ?=
.PHONY: bench-memory
bench-memory: configure
	cmake --build $(BUILD) -j $(JOBS) --target rayfarm rayfarm-worker
	BUILD=$(BUILD) python3 bench/coordinator_memory.py $(MEMORY_FLAGS)

# The service's measures on this machine (bench/service.py): jobs/s accepted, restart to
# resume with 100 jobs queued, the coordinator's CPU per tile with and without the store.
RUNS ?= 5
.PHONY: bench-service
bench-service: configure
	RUNS=$(RUNS) cmake --build $(BUILD) -j $(JOBS) --target bench-service
