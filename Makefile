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

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

# The speed-accuracy trade (docs/trade.md): the showcase, then one scene per feature. Writes
# out/trade/<scene>.csv and .png; the references are cached there. Exit 3 (no setting reaches
# the target PSNR) is a finding, not a failure.
TRADE_FLAGS ?= --width 240 --height 180 --budget 180 --target-psnr 40
trade: build
	mkdir -p out/trade
	for s in scenes/showcase.sdl scenes/trade/soft_shadows.sdl scenes/trade/gloss.sdl \
	         scenes/trade/translucency.sdl; do \
	    $(BUILD)/bin/rayfarm trade $$s --out out/trade $(TRADE_FLAGS); rc=$$?; \
	    [ $$rc -eq 0 ] || [ $$rc -eq 3 ] || exit $$rc; \
	done

clean:
	rm -rf $(BUILD) out

# Farm overhead and scaling on this machine (bench/farm.sh): single process vs local farm,
# medians of alternating repeats, wire bytes per pixel; fails unless the images are identical.
REPEATS ?= 3
.PHONY: bench-farm
bench-farm: build
	REPEATS=$(REPEATS) BUILD=$(BUILD) bash bench/farm.sh
