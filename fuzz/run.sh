#!/usr/bin/env bash
# Runs every fuzz target (or those named after SECONDS) for SECONDS each (default 60), one after the
# other, keeping and growing the corpus in fuzz/corpus/<target>. Needs the nightly toolchain and
# cargo-fuzz (`cargo install cargo-fuzz --locked`). Crashes land in fuzz/artifacts/<target>/; logs in
# fuzz/logs/<target>.log; a summary line per target is printed at the end.
#
#   fuzz/run.sh              # 60 s each
#   fuzz/run.sh 600 ply obj  # ten minutes each for two targets
#   FUZZ_JOBS=2 fuzz/run.sh  # two fuzzing processes per target
set -euo pipefail
cd "$(dirname "$0")"

seconds=${1:-60}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(obj ply stl gltf landmarks project script rig pipeline)
fi
jobs=${FUZZ_JOBS:-1}
parallel=""
if [ "$jobs" -gt 1 ]; then
    parallel="-jobs=$jobs -workers=$jobs"
fi

dict_for() {
    case "$1" in
        obj | ply | stl) echo "-dict=mesh.dict" ;;
        gltf) echo "-dict=gltf.dict" ;;
        landmarks | project | script | rig) echo "-dict=json.dict" ;;
        *) echo "" ;;
    esac
}

# Release with debug assertions (overflow checks, as in `cargo test`), AddressSanitizer for the
# allocation limits.
cargo +nightly fuzz build --debug-assertions
mkdir -p logs
# The rig target's seed is the bundled generic's rig.json (141 kB): copied, not committed twice. Its
# grown corpus is megabytes of rig variants and stays out of git (.gitignore).
mkdir -p corpus/rig
[ -e corpus/rig/generic ] || cp ../assets/generic/rig.json corpus/rig/generic
summary=()
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t"
    # Crashes, out-of-memory and timeouts count; "slow-unit" files (over 10 s) are kept but are not
    # failures: the pipeline target's first input also builds its scan.
    count() { find "artifacts/$t" -name 'crash-*' -o -name 'oom-*' -o -name 'timeout-*' -o -name 'leak-*' | wc -l; }
    before=$(count)
    # -rss_limit_mb / -malloc_limit_mb: a loader that believes a size claim (a 2 GB PLY header) fails
    # here instead of exhausting the machine. -timeout: one input taking longer is a hang.
    # shellcheck disable=SC2046
    cargo +nightly fuzz run --debug-assertions "$t" "corpus/$t" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=60 \
        $parallel -print_final_stats=1 $(dict_for "$t") >"logs/$t.log" 2>&1 || true
    # With several jobs each writes fuzz-N.log; keep them with the target's log.
    for f in fuzz-*.log; do
        if [ -e "$f" ]; then cat "$f" >>"logs/$t.log"; fi
    done
    rm -f fuzz-*.log
    # Executions: the final stats, or the last status line when a crash or timeout ended the run.
    runs=$(awk '/stat::number_of_executed_units/ {s += $2; f = 1} /^#[0-9]+/ {sub("#", "", $1); last = $1}
        END {print f ? s : last + 0}' "logs/$t.log")
    after=$(count)
    summary+=("$t: ${seconds}s, $runs executions, corpus $(ls "corpus/$t" | wc -l) files, $((after - before)) new crash(es)")
done
printf '%s\n' "${summary[@]}"
