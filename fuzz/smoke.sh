#!/usr/bin/env bash
# Builds every fuzz target and runs each one for a short time, seeded from
# the small files in tests/data, the seeds in fuzz/seeds and the kept crash
# inputs in tests/data/fuzz/<target>. Exits non-zero when a target crashes,
# times out, runs out of memory or fails to build.
#
#   fuzz/smoke.sh                 # every target, 10 s each
#   FUZZ_SECONDS=90 fuzz/smoke.sh movingai_map pgm
#
# Environment: FUZZ_SECONDS (time per target, default 10), FUZZ_RUNS (largest
# number of executions per target, default 2000000), FUZZ_VMEM_KB (address
# space of a target, default 262144 = 256 MB), FUZZ_LOG (a file that gets
# one summary line per target). Needs cargo-fuzz; it is installed from
# crates.io when missing. Stable toolchain: no sanitizer (-s none), debug
# assertions on (-a) so integer overflow is a crash. See docs/robustness.md.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${FUZZ_SECONDS:-10}"
runs="${FUZZ_RUNS:-2000000}"
log="${FUZZ_LOG:-}"
vmem_kb="${FUZZ_VMEM_KB:-262144}"
bin_dir="fuzz/target/$(rustc -vV | sed -n "s/^host: //p")/release"

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "smoke: installing cargo-fuzz" >&2
    cargo install cargo-fuzz --locked
fi

cargo fuzz build -s none -a

if [ "$#" -gt 0 ]; then
    targets=("$@")
else
    mapfile -t targets < <(cargo fuzz list)
fi

# Copies the seed files of one target into its (untracked) corpus directory.
seed() {
    local target="$1" dir="fuzz/corpus/$1" f
    mkdir -p "$dir"
    case "$target" in
        movingai_map) cp tests/data/*.map "$dir"/ ;;
        movingai_scen)
            # The first lines of each scenario file: small, every form of line.
            for f in tests/data/*.scen; do
                head -n 40 "$f" >"$dir/$(basename "$f")"
            done
            ;;
        pgm) cp tests/data/ros/*.pgm "$dir"/ ;;
        ros_yaml) cp tests/data/ros/*.yaml tests/data/ros/*.yml "$dir"/ ;;
        scenario_toml)
            # The embedded scenarios (their map files do not resolve from
            # the fuzzer's empty base directory; inline maps do).
            for f in scenarios/*.toml; do
                [ -f "$f" ] && cp "$f" "$dir"/
            done
            ;;
        *) ;;
    esac
    # fuzz/seeds/qtable/small.qt is checks::qtable_seed() (kept current by
    # tests/fuzz_regressions.rs).
    if [ -d "fuzz/seeds/$target" ]; then
        cp fuzz/seeds/"$target"/* "$dir"/
    fi
}

# The libFuzzer dictionary of a target, if there is one.
dict_of() {
    case "$1" in
        movingai_map | movingai_scen) echo fuzz/dicts/movingai.dict ;;
        *) [ -f "fuzz/dicts/$1.dict" ] && echo "fuzz/dicts/$1.dict" || true ;;
    esac
}

status=0
for target in "${targets[@]}"; do
    seed "$target"
    corpora=("fuzz/corpus/$target")
    extra=()
    dict="$(dict_of "$target")"
    if [ -n "$dict" ]; then
        extra+=("-dict=$dict")
    fi
    echo "smoke: $target for ${seconds}s" >&2
    rc=0
    out="$(mktemp)"
    mkdir -p "fuzz/artifacts/$target"
    # The kept crash inputs first, each run once under the same limits (not
    # mixed into the corpus: large ones would slow every mutation).
    kept=()
    if [ -d "tests/data/fuzz/$target" ]; then
        kept=(tests/data/fuzz/"$target"/*)
    fi
    if [ "${#kept[@]}" -gt 0 ]; then
        if ! (
            ulimit -v "$vmem_kb"
            exec "$bin_dir/$target" -timeout=5 -rss_limit_mb=2048 "${kept[@]}"
        ) >"$out" 2>&1; then
            echo "smoke: $target: a kept input in tests/data/fuzz/$target fails:" >&2
            grep -E "panicked|Running:|ERROR: libFuzzer|memory allocation" "$out" | head -n 20 >&2 || true
            status=1
            echo "$target: kept inputs FAILED" >>"${log:-/dev/null}"
            rm -f "$out"
            continue
        fi
        echo "smoke: $target: ${#kept[@]} kept inputs pass" >&2
    fi
    # The binary runs under an address-space limit: without a sanitizer,
    # libFuzzer's -malloc_limit_mb is not enforced, and an allocation beyond
    # the limit aborts the target (a crash) instead.
    (
        ulimit -v "$vmem_kb"
        exec "$bin_dir/$target" -artifact_prefix="fuzz/artifacts/$target/" \
            -max_total_time="$seconds" -runs="$runs" -timeout=5 \
            -rss_limit_mb=2048 -malloc_limit_mb=512 -print_final_stats=1 \
            "${extra[@]}" "${corpora[@]}"
    ) >"$out" 2>&1 || rc=$?
    execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$out" | tail -n 1)"
    rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$out" | tail -n 1)"
    rss="$(sed -n 's/^stat::peak_rss_mb: *//p' "$out" | tail -n 1)"
    slowest="$(sed -n 's/^stat::slowest_unit_time_sec: *//p' "$out" | tail -n 1)"
    took="$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$out" | tail -n 1)"
    if [ "$rc" -eq 0 ]; then
        result=ok
    else
        result="FAILED (exit $rc)"
        status=1
        grep -E "panicked|ERROR: libFuzzer|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory" "$out" | head -n 20 >&2 || true
    fi
    line="$target: ${execs:-?} execs in ${took:-?} s (${rate:-?}/s), peak RSS ${rss:-?} MB, slowest input ${slowest:-?} s: $result"
    echo "smoke: $line" >&2
    if [ -n "$log" ]; then
        echo "$line" >>"$log"
    fi
    rm -f "$out"
done
exit "$status"
