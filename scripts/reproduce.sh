#!/usr/bin/env bash
# Regenerates every table and figure of Grimm et al. 2004 that this project
# reproduces into one folder, with an index.md that shows all of them.
#
#   scripts/reproduce.sh [OUT_DIR]        (default: out/reproduce)
#
# Environment:
#   CURVIPEEL_DATA_DIR  the data folder (default: the user cache, filled on first use; see `curvipeel data path`)
#   SWEEP_STEP          Figure 12's rotation step in degrees (default 10; the
#                       paper's 2 takes about 35 minutes on 2 cores, see below)
#   SIZES               Figure 12's image sizes (paper: "256 512")
#   VTK_PYTHON          a Python with vtk and numpy (python3 -m venv ENV &&
#                       ENV/bin/pip install vtk numpy): error-vs-time then puts
#                       VTK's Bunyk ray caster and projected tetrahedra on the
#                       same axes, with the reference of VTK's model
#   EVT_FACTORS, EVT_FRAMES  error-vs-time's Δs factors (default 4,1,0.25) and
#                       frames per configuration (default 3)
#
# Budget: the whole script is meant to finish in under 15 minutes on 2 cores
# (llvmpipe). Figure 12 dominates: one angle at 256² and 512² costs about
# 11.6 s for the three curvilinear datasets with the fast frame (417 s for
# 36 angles, 2026-12-15, commit 8ed3f62), so the paper's 180 angles take
# ~35 min. This script therefore rotates in 10° steps by default (the whole
# script: 7.4 min) and index.md says so; SWEEP_STEP=2 gives the paper's
# sweep. error-vs-time on the three real datasets at 256² adds about 14 min
# with VTK (Blunt Fin 1.1 min, LOX Post 5.8 min, Neghip ~7 min on the shared
# 2-core VM, 2026-12-19, commit a63d8dd); EVT_FRAMES=2 or EVT_FACTORS=4,1
# shorten it.
#
# Output is deterministic apart from timing columns (marked † in index.md).
# View (c) is rendered on a synthetic stand-in of the Delta Wing, which could
# not be obtained; every output says so.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=${1:-out/reproduce}
SWEEP_STEP=${SWEEP_STEP:-10}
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
  "$BIN" "$@" >"$OUT/$name.log"
  echo "   $name took $(( $(date +%s) - t0 )) s" >&2
}

# Each command writes its files and an index.md (links relative to its own
# folder) into $OUT/<name>/; `index` stitches them, in this order, into
# $OUT/index.md and checks that every link resolves.
step table2        table2        --out "$OUT/table2"
step table1        table1        --out "$OUT/table1"
step figure10      figure10      --out "$OUT/figure10"
step figure3       figure3       --out "$OUT/figure3"
step figure4       figure4       --out "$OUT/figure4"
step figure9       steps         --out "$OUT/figure9"
step figure12      sweep         --dataset bluntfin,post,deltawing --step "$SWEEP_STEP" \
                                 --sizes "${SIZES// /,}" --out "$OUT/figure12"
# Error against run time on the three real datasets at 256² (the size of the
# VTK-model reference), three Δs factors, 3 frames per configuration.
EVT_VTK=()
if [ -n "${VTK_PYTHON:-}" ]; then EVT_VTK=(--vtk-python "$VTK_PYTHON"); fi
step error_vs_time error-vs-time --dataset bluntfin,post,neghip --sizes 256 \
                                 --factors "${EVT_FACTORS:-4,1,0.25}" --frames "${EVT_FRAMES:-3}" \
                                 "${EVT_VTK[@]}" --out "$OUT/error_vs_time"
elapsed=$(( $(date +%s) - start ))
"$BIN" index "$OUT" --note "Figure 12 rotates in ${SWEEP_STEP}° steps (the paper: 2°) at ${SIZES// /² and }². This run took ${elapsed} s †."

echo "done in $(( $(date +%s) - start )) s: $OUT/index.md" >&2
