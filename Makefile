# The two commands of the README: `make demo` and `make test` (plus `make bench`).
# Each installs missing Debian packages, configures (Release), builds and runs.

BUILD ?= build
JOBS ?= $(shell nproc)
SHARED_DATA ?= ../shared/data
WERROR ?= $(if $(CI),ON,OFF)

.PHONY: all deps configure build app demo test test-asan test-tsan kill-test bench fuzz format clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DJUSTASK_WERROR=$(WERROR) > $(BUILD).configure.log 2>&1 || (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The demo and the benchmarks need only the command-line program, not the test binaries
# (about 7.5 of the full build's 12.5 minutes on the 2-core machine).
app: configure
	@cmake --build $(BUILD) -j $(JOBS) --target justask

demo: app
	./$(BUILD)/app/justask demo --out $(BUILD)/demo

# After the tests, how many skipped and why (one line per reason); the status stays ctest's.
test: build
	cd $(BUILD) && { ctest --output-on-failure -j $(JOBS); status=$$?; \
	  bash $(CURDIR)/scripts/skip-summary.sh Testing/Temporary/LastTest.log; exit $$status; }

# The crash-consistency run of docs/RELIABILITY.md: 20 kills per resumable job, the full disk.
kill-test: app
	/usr/bin/python3 scripts/kill_schedule.py --justask $(BUILD)/app/justask --kills 20 --full-disk

# The suite under sanitizers (docs/RELIABILITY.md, "Sanitizers"; scripts/sanitize.sh): the whole
# of it under ASan + UBSan in build-asan, the multi-threaded tests under TSan in build-tsan.
test-asan: deps
	@JOBS=$(JOBS) bash scripts/sanitize.sh asan

test-tsan: deps
	@JOBS=$(JOBS) bash scripts/sanitize.sh tsan

bench: app
	@if [ -d $(SHARED_DATA)/matterport/connectivity ]; then \
	  ./$(BUILD)/app/justask bench sim --graphs $(SHARED_DATA)/matterport/connectivity --json $(BUILD)/bench-sim.json; \
	else \
	  ./$(BUILD)/app/justask demo --out $(BUILD)/demo > /dev/null && \
	  ./$(BUILD)/app/justask bench sim --graphs $(BUILD)/demo/dataset/connectivity --json $(BUILD)/bench-sim.json; \
	fi
	./$(BUILD)/app/justask bench render --json $(BUILD)/bench-render.json
	./$(BUILD)/app/justask bench features --json $(BUILD)/bench-features.json
	@if [ -d $(SHARED_DATA)/r2r ]; then \
	  OPENBLAS_NUM_THREADS=1 ./$(BUILD)/app/justask bench train --graphs $(SHARED_DATA)/matterport/connectivity \
	    --vocab $(SHARED_DATA)/r2r/train_vocab.txt --tasks $(SHARED_DATA)/r2r/R2R_train.json --json $(BUILD)/bench-train.json; \
	fi

# libFuzzer harnesses for every loader and the web app's request handlers (docs/RELIABILITY.md):
# FUZZ_SECONDS per harness (default 60), or FUZZ_RUNS=1000000 to stop at a number of runs.
fuzz: deps
	@bash scripts/fuzz.sh

format:
	@clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf $(BUILD) $(BUILD).configure.log build-asan build-asan.configure.log build-tsan build-tsan.configure.log
