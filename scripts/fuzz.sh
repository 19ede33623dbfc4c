#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs every libFuzzer target of a fuzz build for FUZZ_SECONDS each (or until
# FUZZ_RUNS executions), one after the other in a single process
# (docs/design/fuzzing.md).
#   scripts/fuzz.sh BUILD_DIR [TARGET...]
#   scripts/fuzz.sh --merge BUILD_DIR [TARGET...]   minimize tests/fuzz/corpus/<target>/, adding
#       the inputs of earlier runs under FUZZ_MERGE_MAX_BYTES (512) that add coverage
# Each target starts from a scratch copy of its committed corpus
# (BUILD_DIR/fuzz-corpus/<target>), so new inputs never land in the tree;
# crashes, leaks, timeouts and OOMs are written to BUILD_DIR/fuzz-artifacts/<target>/.
# Exits 1 when any target found something.
set -uo pipefail
merge=0
if [ "${1:-}" = "--merge" ]; then merge=1; shift; fi
build=${1:?usage: fuzz.sh BUILD_DIR [TARGET...]}
shift
seconds=${FUZZ_SECONDS:-60}
runs=${FUZZ_RUNS:--1}  # stop after this many executions (-1: only the time budget)
src=$(cd "$(dirname "$0")/.." && pwd)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for exe in "$build"/bin/*_fuzz; do targets+=("$(basename "${exe%_fuzz}")"); done
fi
for t in "${targets[@]}"; do  # a name the build has no target for is a usage error, not a finding
  if [ ! -x "$build/bin/${t}_fuzz" ]; then
    known=$(cd "$build/bin" 2>/dev/null && ls -- *_fuzz 2>/dev/null | sed 's/_fuzz$//' | paste -sd' ')
    echo "fuzz: no target '$t' in $build (targets: ${known:-none built}; name them without _fuzz)" >&2
    exit 2
  fi
done
if [ $merge -eq 1 ]; then
  # Keeps the inputs that add coverage, renamed by content; regression inputs
  # (regress-*) and hand-made hostile inputs (hostile-*) keep their names.
  for t in "${targets[@]}"; do
    corpus="$src/tests/fuzz/corpus/$t"
    rm -rf "$build/merge/$t" && mkdir -p "$build/merge/$t/in" "$build/merge/$t/out"
    find "$corpus" -maxdepth 1 -type f ! -name 'regress-*' ! -name 'hostile-*' -exec mv {} "$build/merge/$t/in/" \;
    # Small inputs found by earlier runs are offered too (the committed corpus stays small).
    if [ -d "$build/fuzz-corpus/$t" ]; then
      find "$build/fuzz-corpus/$t" -maxdepth 1 -type f -size -"${FUZZ_MERGE_MAX_BYTES:-512}"c \
        -exec cp -n {} "$build/merge/$t/in/" \;
    fi
    cp "$corpus"/* "$build/merge/$t/out/" 2>/dev/null || true  # already kept: merge adds to them
    "$build/bin/${t}_fuzz" -merge=1 "$build/merge/$t/out" "$build/merge/$t/in" 2>"$build/merge/$t.log" || {
      echo "fuzz: merge of $t failed, inputs left in $build/merge/$t/in" >&2
      exit 1
    }
    find "$build/merge/$t/out" -type f ! -name 'regress-*' ! -name 'hostile-*' -exec cp {} "$corpus/" \;
    echo "fuzz: $t: $(ls "$corpus" | wc -l) files, $(du -cb "$corpus"/* | tail -1 | cut -f1) bytes" >&2
  done
  exit 0
fi
failed=()
for t in "${targets[@]}"; do
  work="$build/fuzz-corpus/$t"
  art="$build/fuzz-artifacts/$t"
  mkdir -p "$work" "$art"
  cp -n "$src/tests/fuzz/corpus/$t/"* "$work/" 2>/dev/null || true
  echo "fuzz: $t for ${seconds} s" >&2
  if ! "$build/bin/${t}_fuzz" "$work" -max_total_time="$seconds" -runs="$runs" -timeout=10 -rss_limit_mb=2048 \
      -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$art/" 2>"$build/fuzz-$t.log"; then
    failed+=("$t")
    echo "fuzz: $t FAILED, see $build/fuzz-$t.log and $art/" >&2
  fi
  grep -E '^stat::number_of_executed_units' "$build/fuzz-$t.log" >&2 || true
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: findings in ${failed[*]}" >&2
  exit 1
fi
