#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Trains initial context probabilities for v4 (docs/format/v4.md §4.4) the way
# codec/src/v4/v4_context_init.inc, the table of syntax revision 4, was made
# (this script at commit d9715b3, session 12): imports every real clip in
# ../shared/data/motion (or $SIGNTS_SHARED_DIR/data/motion, as the tests find
# it) at 25 fps (as scripts/codecs-table.sh does) and runs
# build/bin/v4-train-contexts on them. The generator's synthetic motion is not
# used. That table is normative and frozen: a decoder of revision 4 starts from
# it, so the encoder may change but the table may not. A table trained here is
# for a new syntax revision (keep the old one for the revision it belongs to).
#
# Usage: scripts/v4-train-contexts.sh [BUILD_DIR] [OUT.inc]
#          OUT.inc defaults to BUILD_DIR/v4_context_init.trained.inc
#        scripts/v4-train-contexts.sh --check [BUILD_DIR]
#          trains into a temporary file and compares it with the frozen table:
#          fails unless it is well formed and trains at least 90 % of the
#          contexts the frozen table does (the training still works, and the
#          encoder has not drifted from what revision 4 was trained on).
set -euo pipefail
check=0
if [ "${1:-}" = "--check" ]; then
  check=1
  shift
fi
build=${1:-build}
root="$(cd "$(dirname "$0")/.." && pwd)"
frozen="$root/codec/src/v4/v4_context_init.inc"
out=${2:-$build/v4_context_init.trained.inc}
signts="$build/bin/signts"
shared="${SIGNTS_SHARED_DIR:-$root/../shared}/data/motion"  # as the tests find it
[ -d "$shared" ] || { echo "v4-train-contexts.sh: no $shared" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
[ $check -eq 0 ] || out="$work/trained.inc"
clips=()
while IFS= read -r f; do
  rel=${f#"$shared"/}
  name=${rel//\//-}; name=${name%.*}
  if "$signts" import -q --fps 25 "$f" -o "$work/$name.baf" 2>"$work/err"; then
    clips+=("$work/$name.baf")
  else
    echo "import failed: $f: $(cat "$work/err")" >&2
  fi
done < <(find "$shared" -type f \( -name '*.bvh' -o -name '*.pose' -o -name '*.json' \) | sort)
# The group flags (contexts 0..23: valid, group_moves) stay untrained, so that an
# absent or still signer costs what it cost in revision 3.
"$build/bin/v4-train-contexts" --first 24 --min-weight 8 -o "$out" "${clips[@]}"
[ $check -eq 1 ] || exit 0
# {index, p0} pairs: indices 24..5475 (the group flags stay untrained), p0
# within the coder's range (kProbMin..kProbMax of 32768).
awk -v frozen="$frozen" '
  function pairs(file, arr,   line, n, f) {
    n = 0
    while ((getline line < file) > 0)
      if (line ~ /^[{][0-9]+, [0-9]+[}],$/) {
        gsub(/[{},]/, " ", line)
        split(line, f, " ")
        arr[f[1]] = f[2]
        ++n
      }
    return n
  }
  BEGIN {
    nf = pairs(frozen, fz)
    nt = pairs(ARGV[1], tr)
    ARGV[1] = ""
    if (nt == 0) { print "v4-train-contexts.sh --check: the trained table is empty" > "/dev/stderr"; exit 1 }
    same = 0; dp = 0
    for (k in tr) {
      if (k + 0 < 24 || k + 0 > 5475 || tr[k] + 0 < 31 || tr[k] + 0 > 32737) {
        print "v4-train-contexts.sh --check: bad entry {" k ", " tr[k] "}" > "/dev/stderr"
        exit 1
      }
      if (k in fz) { ++same; d = tr[k] - fz[k]; dp += d < 0 ? -d : d }
    }
    printf "v4-train-contexts.sh --check: %d contexts trained, %d of them among the frozen table'"'"'s %d, mean |p0 change| %.0f of 32768\n", nt, same, nf, same ? dp / same : 0
    exit (same >= 0.9 * nf) ? 0 : 1
  }' "$out"
