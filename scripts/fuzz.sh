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
    "$fuzzer" -merge=1 -rss_limit_mb=2048 -timeout=10 "$work/merged/$h" "tests/fuzz/corpus/$h" "$work/corpus/$h"
    rm -rf "tests/fuzz/corpus/$h"
    mv "$work/merged/$h" "tests/fuzz/corpus/$h"
    echo "fuzz: tests/fuzz/corpus/$h: $(ls "tests/fuzz/corpus/$h" | wc -l) inputs"
    continue
  fi
  echo "fuzz: $h for $mode s (log $work/$h.log)"
  if ! "$fuzzer" "$work/corpus/$h" "tests/fuzz/corpus/$h" "${dict[@]}" -max_total_time="$mode" \
      -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$work/artifacts/$h/" \
      > "$work/$h.log" 2>&1; then
    echo "fuzz: $h found something: $(ls "$work/artifacts/$h")"
    tail -40 "$work/$h.log"
    status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+ +DONE" "$work/$h.log" || true
done
exit $status
