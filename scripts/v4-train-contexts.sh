#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Regenerates codec/src/v4/v4_context_init.inc, the initial context
# probabilities of v4 syntax revision 4 (docs/format/v4.md §4.4): imports every
# real clip in ../shared/data/motion (or $SIGNTS_SHARED_DIR/data/motion, as the tests
# find it) at 25 fps (as scripts/codecs-table.sh does)
# and runs build/bin/v4-train-contexts on them. The generator's synthetic motion
# is not used. Rebuild afterwards; a changed table is a new syntax revision
# (keep the old one for the revision it belongs to), never an edit of this one.
# Usage: scripts/v4-train-contexts.sh [BUILD_DIR] [OUT.inc]
set -euo pipefail
build=${1:-build}
root="$(cd "$(dirname "$0")/.." && pwd)"
out=${2:-$root/codec/src/v4/v4_context_init.inc}
signts="$build/bin/signts"
shared="${SIGNTS_SHARED_DIR:-$root/../shared}/data/motion"  # as the tests find it
[ -d "$shared" ] || { echo "v4-train-contexts.sh: no $shared" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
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
