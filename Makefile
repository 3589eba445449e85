# pdamp: the two commands of the README's quick start, and a few helpers.
#   make run   installs missing Debian packages, builds in Release, runs the shipped demo
#   make test  the same set-up, then every test through CTest, the MPI tests included (built in build-mpi)
#   make test-sanitize  every test again, built by clang 14 with AddressSanitizer and UndefinedBehaviorSanitizer
#   make fuzz  the libFuzzer harnesses of tests/fuzz, FUZZ_TIME seconds each, one after the other
#   (docs/reliability.md, "Sanitizers" and "Fuzzing")
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
DEMO ?= examples/demo_damper.yaml
DEMO_OUT ?= results/demo
MPI_DIR ?= build-mpi
SANITIZE_DIR ?= build-sanitize
FUZZ_DIR ?= build-fuzz
FUZZ_TIME ?= 600
# The sanitizer builds: -O2 with debug information and assert() on; clang 14 (docs/reliability.md says why).
SANITIZE_CONFIG = -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DPDAMP_BUILD_BENCH=OFF
# Leak reports from third-party code only (tests/sanitize/*.supp say which); any report stops the program.
export LSAN_OPTIONS = suppressions=$(CURDIR)/tests/sanitize/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS = print_stacktrace=1:halt_on_error=1:suppressions=$(CURDIR)/tests/sanitize/ubsan.supp
export ASAN_OPTIONS = detect_leaks=1:check_initialization_order=1

.PHONY: all setup setup-clang configure build run test test-mpi test-sanitize fuzz bench clean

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
	@$(MAKE) --no-print-directory test-mpi

# The MPI tests (docs/scaling.md) need a build with PDAMP_MPI; the default build stays without MPI. Only the
# MPI test program and pdamp are built there.
test-mpi: setup
	@cmake -S . -B $(MPI_DIR) -DCMAKE_BUILD_TYPE=Release -DPDAMP_MPI=ON -DPDAMP_BUILD_BENCH=OFF > /dev/null
	@cmake --build $(MPI_DIR) -j $(JOBS) --target test_mpi pdamp
	@cd $(MPI_DIR) && ctest --output-on-failure -L mpi --timeout 1500

setup-clang: setup
	@bash scripts/setup.sh --clang

# TMPDIR: a scratch folder of its own. The CLI tests name theirs after the test in the temporary directory, and
# a normal suite running beside this one on the same machine would otherwise remove them under it.
test-sanitize: setup-clang
	@cmake -S . -B $(SANITIZE_DIR) $(SANITIZE_CONFIG) -DPDAMP_SANITIZE=ON > /dev/null
	@cmake --build $(SANITIZE_DIR) -j $(JOBS)
	@mkdir -p $(SANITIZE_DIR)/tmp
	@cd $(SANITIZE_DIR) && TMPDIR=$(CURDIR)/$(SANITIZE_DIR)/tmp ctest --output-on-failure -j $(JOBS) --timeout 3600

fuzz: setup-clang
	@cmake -S . -B $(FUZZ_DIR) $(SANITIZE_CONFIG) -DPDAMP_BUILD_FUZZERS=ON -DPDAMP_BUILD_TESTS=OFF > /dev/null
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers
	@bash scripts/fuzz.sh $(FUZZ_DIR) $(FUZZ_TIME)

bench: build
	@$(BUILD_DIR)/pdamp bench dem

clean:
	@rm -rf $(BUILD_DIR) $(MPI_DIR) $(SANITIZE_DIR) $(FUZZ_DIR)
