# exorehab — two commands for a fresh Debian 12 machine: `make demo` and `make test`.
BUILD_DIR ?= build
JOBS      ?= $(shell nproc)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
  CMAKE_FLAGS += -DEXOREHAB_WERROR=ON
endif

.PHONY: all deps configure build demo test test-sanitize bench fuzz fuzz-quick format clean

all: build

deps:
	@bash scripts/setup-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job: a 10-step walk of the simulated patient-exoskeleton with the online planner, and
# its report (one HTML page).
demo: build
	@$(BUILD_DIR)/exorehab walk --strategy op --steps 10 -o runs/demo
	@$(BUILD_DIR)/exorehab report runs/demo -o runs/demo/report
	@echo "demo: the walk's report is $(CURDIR)/runs/demo/report/index.html (open it in a browser)"

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer, in its own build
# directory: any memory error, leak or undefined behaviour aborts the test that meets it.
SANITIZE_DIR ?= $(BUILD_DIR)-sanitize
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
test-sanitize: deps
	@cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEXOREHAB_SANITIZE=ON \
	  $(CMAKE_FLAGS) >/dev/null
	@$(SANITIZE_ENV) cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@cd $(SANITIZE_DIR) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS)

bench: build
	@$(BUILD_DIR)/exorehab bench plan

# libFuzzer, one target per reader of outside input, FUZZ_SECONDS each (fuzz-quick: 10 s each,
# seed 1: what .ci/run runs).
# New inputs go to $(FUZZ_DIR)/corpus/NAME; the committed seeds fuzz/corpus/NAME are read only.
# A finding stops the run with its input in $(FUZZ_DIR)/artifacts/ (replay: the target + file).
FUZZ_DIR ?= $(BUILD_DIR)-fuzz
FUZZ_SECONDS ?= 60
# libFuzzer's seed: 0 draws one per run; fuzz-quick (CI) fixes it, so that CI replays the same inputs.
FUZZ_SEED ?= 0
FUZZ_TARGETS := planner plan_line controller_yaml simulator_yaml model_yaml gait_yaml \
  campaign_spec pace set
fuzz: deps
	@cmake -S . -B $(FUZZ_DIR) -DCMAKE_CXX_COMPILER=clang++ -DEXOREHAB_BUILD_FUZZ=ON \
	  -DEXOREHAB_BUILD_TESTS=OFF -DEXOREHAB_BUILD_BENCH=OFF -DEXOREHAB_BUILD_APPS=OFF \
	  -DEXOREHAB_BUILD_PYTHON=OFF \
	  $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS)
	@mkdir -p $(FUZZ_DIR)/artifacts
	@set -e; for name in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$name; \
	  seeds=; [ -d fuzz/corpus/$$name ] && seeds=fuzz/corpus/$$name; \
	  echo "fuzz: $$name for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_DIR)/fuzz/fuzz_$$name -max_total_time=$(FUZZ_SECONDS) -seed=$(FUZZ_SEED) -timeout=10 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=$(FUZZ_DIR)/artifacts/$$name- \
	    $(FUZZ_DIR)/corpus/$$name $$seeds 2>$(FUZZ_DIR)/$$name.log \
	    || { tail -n 40 $(FUZZ_DIR)/$$name.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|stat::new_units_added" $(FUZZ_DIR)/$$name.log \
	    | tr '\n' ' '; echo; \
	done

fuzz-quick:
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=10 FUZZ_SEED=1

format:
	@clang-format -i $$(git ls-files '*.hpp' '*.cpp')

clean:
	@rm -rf $(BUILD_DIR) $(FUZZ_DIR) $(SANITIZE_DIR)
