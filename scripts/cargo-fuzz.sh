#!/usr/bin/env bash
# Coverage-guided fuzzing (cargo-fuzz, libFuzzer) of every input kind (the
# one target `input`, its kind named by $CURVIPEEL_FUZZ_INPUT; the kinds are
# those `make_corpus --list` prints, made from the input formats' table),
# each kind for SECONDS, then a table: executions, coverage at the end (cov:
# edges, ft: features), corpus size, slowest input (s), peak RSS (MB, with
# AddressSanitizer) and what libFuzzer saved (crash-, timeout-, oom- files
# under scripts/fuzz/artifacts/TARGET/; libFuzzer stops a target at its
# first crash).
#
#   scripts/cargo-fuzz.sh [SECONDS] [TARGET...]     (default 60 s, all targets)
#
# Needs a nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz --locked`).
# Environment: CORPUS (default scripts/fuzz/corpus, seeded by make_corpus
# with the seeds `curvipeel fuzz` mutates), TARGET_DIR (default
# scripts/fuzz/target), JOBS (targets run at once, default 1), LOGS (default
# $TARGET_DIR/logs). libFuzzer options: -rss_limit_mb=2048 -timeout=1 (an
# input over 1 s is a finding, as in `curvipeel fuzz`).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
fuzz_dir="$root/scripts/fuzz"
target_dir="${TARGET_DIR:-$fuzz_dir/target}"
corpus="${CORPUS:-$fuzz_dir/corpus}"
logs="${LOGS:-$target_dir/logs}"
jobs="${JOBS:-1}"
cd "$root"
cargo +nightly fuzz build --fuzz-dir "$fuzz_dir" --target-dir "$target_dir"
make_corpus="$target_dir/x86_64-unknown-linux-gnu/release/make_corpus"
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <("$make_corpus" --list)
"$make_corpus" "$corpus" >/dev/null
mkdir -p "$logs"

run_one() {
    local t="$1"
    mkdir -p "$fuzz_dir/artifacts/$t"
    CURVIPEEL_FUZZ_INPUT="$t" cargo +nightly fuzz run --fuzz-dir "$fuzz_dir" \
        --target-dir "$target_dir" input "$corpus/$t" -- \
        -artifact_prefix="$fuzz_dir/artifacts/$t/" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=1 -print_final_stats=1 \
        >"$logs/$t.log" 2>&1 || true
}
running=0
for t in "${targets[@]}"; do
    run_one "$t" &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

printf '%-7s %10s %8s %6s %6s %6s %8s %8s %6s %8s %5s\n' \
    target execs exec/s cov ft corp slowest peakMB crash timeout oom
for t in "${targets[@]}"; do
    log="$logs/$t.log"
    last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    slow=$(sed -n 's/^stat::slowest_unit_time_sec: *//p' "$log" | tail -1)
    peak=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
    cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
    ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
    corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last")
    art="$fuzz_dir/artifacts/$t"
    count() { find "$art" -maxdepth 1 -name "$1-*" 2>/dev/null | wc -l; }
    printf '%-7s %10s %8s %6s %6s %6s %8s %8s %6s %8s %5s\n' "$t" "${execs:-?}" "${rate:-?}" \
        "${cov:-?}" "${ft:-?}" "${corp:-?}" "${slow:-?}" "${peak:-?}" \
        "$(count crash)" "$(count timeout)" "$(count oom)"
done
echo "logs: $logs; findings: $fuzz_dir/artifacts/TARGET/"
