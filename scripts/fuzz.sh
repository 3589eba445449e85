#!/usr/bin/env bash
# Runs the libFuzzer harnesses built in BUILD_DIR (make fuzz), one after the other, SECONDS each.
#   scripts/fuzz.sh BUILD_DIR SECONDS [HARNESS ...]   fuzz (default: every harness); the inputs found go to
#                                                      BUILD_DIR/fuzz/corpus/<harness>, crashes, hangs and leaks
#                                                      to BUILD_DIR/fuzz/artifacts/<harness>/, the log to
#                                                      BUILD_DIR/fuzz/<harness>.log
#   scripts/fuzz.sh BUILD_DIR merge [HARNESS ...]      minimises tests/fuzz/corpus/<harness> together with the
#                                                      inputs found (-merge=1) and replaces the repo's corpus
# docs/reliability.md, "Fuzzing", says what counts as a finding and what to do with one.
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1
mode=$2
shift 2
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(case_yaml packing_csv gmsh)
fi
status=0
for h in "${harnesses[@]}"; do
  fuzzer="$build/tests/fuzz/fuzz_$h"
  work="$build/fuzz"
  mkdir -p "$work/corpus/$h" "$work/artifacts/$h"
  dict=()
  if [ -f "tests/fuzz/$h.dict" ]; then
    dict=(-dict="tests/fuzz/$h.dict")
  fi
  if [ "$mode" = merge ]; then
    rm -rf "$work/merged/$h"
    mkdir -p "$work/merged/$h"
    # -use_counters=0: an input is kept for the edges it covers, not for how often it runs them, which keeps
    # the corpus to a few hundred files.
    "$fuzzer" -merge=1 -use_counters=0 -rss_limit_mb=2048 -timeout=10 "$work/merged/$h" "tests/fuzz/corpus/$h" \
      "$work/corpus/$h"
    rm -rf "tests/fuzz/corpus/$h"
    mv "$work/merged/$h" "tests/fuzz/corpus/$h"
    echo "fuzz: tests/fuzz/corpus/$h: $(ls "tests/fuzz/corpus/$h" | wc -l) inputs"
    continue
  fi
  echo "fuzz: $h for $mode s (log $work/$h.log)"
  # -fork=1 with -ignore_timeouts and -ignore_ooms: a case that asks for a mesh of millions of elements takes
  # its time and memory, which is no finding (docs/reliability.md), so such inputs are kept for a look and the
  # run goes on; a crash, a sanitizer report or a leak stops it.
  if ! "$fuzzer" "$work/corpus/$h" "tests/fuzz/corpus/$h" "${dict[@]}" -max_total_time="$mode" -fork=1 \
      -ignore_timeouts=1 -ignore_ooms=1 -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$work/artifacts/$h/" \
      > "$work/$h.log" 2>&1; then
    echo "fuzz: $h found something: $(ls "$work/artifacts/$h")"
    tail -40 "$work/$h.log"
    status=1
  fi
  grep -E "^#[0-9]+:" "$work/$h.log" | tail -n 1 || true
  ls "$work/artifacts/$h"
done
exit $status
