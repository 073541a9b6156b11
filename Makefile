# exorehab — two commands for a fresh Debian 12 machine: `make demo` and `make test`.
BUILD_DIR ?= build
JOBS      ?= $(shell nproc)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
  CMAKE_FLAGS += -DEXOREHAB_WERROR=ON
endif

.PHONY: all deps configure build demo test bench fuzz format clean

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

bench: build
	@$(BUILD_DIR)/exorehab bench plan

fuzz: deps
	@cmake -S . -B $(BUILD_DIR)-fuzz -DCMAKE_CXX_COMPILER=clang++ -DEXOREHAB_BUILD_FUZZ=ON \
	  -DEXOREHAB_BUILD_TESTS=OFF -DEXOREHAB_BUILD_BENCH=OFF -DEXOREHAB_BUILD_APPS=OFF >/dev/null
	@cmake --build $(BUILD_DIR)-fuzz -j $(JOBS)
	@mkdir -p $(BUILD_DIR)-fuzz/corpus $(BUILD_DIR)-fuzz/artifacts
	@$(BUILD_DIR)-fuzz/fuzz/fuzz_planner -max_total_time=60 -artifact_prefix=$(BUILD_DIR)-fuzz/artifacts/ $(BUILD_DIR)-fuzz/corpus

format:
	@clang-format -i $$(git ls-files '*.hpp' '*.cpp')

clean:
	@rm -rf $(BUILD_DIR) $(BUILD_DIR)-fuzz
