# pdamp: the two commands of the README's quick start, and a few helpers.
#   make run   installs missing Debian packages, builds in Release, runs the shipped demo
#   make test  the same set-up, then every test through CTest
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
DEMO ?= examples/demo_damper.yaml
DEMO_OUT ?= results/demo

.PHONY: all setup configure build run test bench clean

all: build

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release > /dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

run: build
	@$(BUILD_DIR)/pdamp run $(DEMO) --out $(DEMO_OUT) --force

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 1500

bench: build
	@$(BUILD_DIR)/pdamp bench dem

clean:
	@rm -rf $(BUILD_DIR)
