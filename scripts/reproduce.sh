#!/usr/bin/env bash
# Regenerates every table and figure of Grimm et al. 2004 that this project
# reproduces into one folder, with an index.md that shows all of them.
#
#   scripts/reproduce.sh [OUT_DIR]        (default: out/reproduce)
#
# Environment:
#   CURVIPEEL_DATA_DIR  the data directory (default ../shared/data)
#   SWEEP_STEP          Figure 12's rotation step in degrees (paper: 2)
#   SIZES               Figure 12's image sizes (paper: "256 512")
#
# Output is deterministic apart from timing columns (marked † in index.md).
# View (c) is rendered on a synthetic stand-in of the Delta Wing, which could
# not be obtained; every output says so.
#
# PHASE 1 SKELETON: the subcommands below are being wired to the renderer;
# until then this script stops at the first one that is not implemented.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=${1:-out/reproduce}
SWEEP_STEP=${SWEEP_STEP:-2}
SIZES=${SIZES:-"256 512"}

cargo build --release --locked
BIN=target/release/curvipeel

rm -rf "$OUT"
mkdir -p "$OUT"
start=$(date +%s)
step() {
  local name=$1
  shift
  echo "== $name: $*" >&2
  local t0
  t0=$(date +%s)
  "$BIN" "$@"
  echo "   $name took $(( $(date +%s) - t0 )) s" >&2
}

# Each command writes its files and a section.md (Markdown, links relative
# to its own folder) into $OUT/<name>/; `index` stitches the sections, in
# this order, into $OUT/index.md and checks that every link resolves.
step table2       table2        --out "$OUT/table2"
step table1       table1        --out "$OUT/table1"
step figure10     figure10      --out "$OUT/figure10"
step figure3      figure3       --out "$OUT/figure3"
step figure4      figure4       --out "$OUT/figure4"
step figure9      steps         --out "$OUT/figure9"
for d in bluntfin post deltawing; do
  # shellcheck disable=SC2086
  step "figure12 $d" sweep --dataset "$d" --step "$SWEEP_STEP" --sizes ${SIZES// /,} --out "$OUT/figure12/$d"
done
step error-vs-time error-vs-time --dataset bluntfin --out "$OUT/error_vs_time"
step index        index         "$OUT"

echo "done in $(( $(date +%s) - start )) s: $OUT/index.md" >&2
