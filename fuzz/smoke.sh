#!/usr/bin/env bash
# Builds every fuzz target and runs each one for a short time, seeded from
# the small files in tests/data, the seeds in fuzz/seeds and the kept crash
# inputs in tests/data/fuzz/<target>. Exits non-zero when a target crashes,
# times out, runs out of memory or fails to build. `.ci/run` runs it.
#
#   fuzz/smoke.sh                 # every target, 10 s each
#   FUZZ_SECONDS=90 fuzz/smoke.sh movingai_map pgm
#
# Environment: FUZZ_SECONDS (time per target, default 10), FUZZ_RUNS (largest
# number of executions per target, default 2000000), FUZZ_VMEM_KB (address
# space of a target, default 262144 = 256 MB), FUZZ_LOG (a file that gets
# one summary line per target), FUZZ_TARGET_DIR (the fuzz build's target
# directory, default fuzz/target; never the main crate's target/),
# FUZZ_OPT_LEVEL (the build's opt-level, default 3 as cargo-fuzz's release
# build; CI uses 1, a quarter less CPU time to build, docs/robustness.md),
# FUZZ_JOBS (targets fuzzed at once, default 1; their reports are printed
# in the targets' order when all are done).
#
# Needs cargo and a C++ compiler (libfuzzer-sys compiles libFuzzer), not
# cargo-fuzz: it runs the `cargo build` that `cargo fuzz build -s none -a`
# runs (cargo-fuzz 0.13), with the same RUSTFLAGS, so the binaries are the
# same and `cargo fuzz run -s none -a TARGET` afterwards reuses them. Stable
# toolchain: no sanitizer (-s none), debug assertions on (-a; overflow checks
# follow them) so an integer overflow is a crash. See docs/robustness.md.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${FUZZ_SECONDS:-10}"
runs="${FUZZ_RUNS:-2000000}"
log="${FUZZ_LOG:-}"
vmem_kb="${FUZZ_VMEM_KB:-262144}"
host="$(rustc -vV | sed -n "s/^host: //p")"
target_dir="${FUZZ_TARGET_DIR:-fuzz/target}"
opt_level="${FUZZ_OPT_LEVEL:-3}"
jobs="${FUZZ_JOBS:-1}"
case "$jobs" in
    '' | *[!0-9]* | 0)
        echo "smoke: FUZZ_JOBS is '$jobs'; expected a whole number of targets to run at once, at least 1" >&2
        exit 2
        ;;
esac
case "$opt_level" in
    0 | 1 | 2 | 3) ;;
    *)
        echo "smoke: FUZZ_OPT_LEVEL is '$opt_level'; expected 0, 1, 2 or 3" >&2
        exit 2
        ;;
esac
bin_dir="$target_dir/$host/release"

# The RUSTFLAGS of `cargo fuzz build -s none -a` on Linux, in its order
# (cargo-fuzz 0.13.2, src/project.rs: `Project::cargo`): SanitizerCoverage
# with inline 8-bit counters, a PC table, comparison tracing and stack depth
# (what libFuzzer reads), `cfg(fuzzing)`, no branch folding, debug
# assertions, one codegen unit (so ThinLTO can still inline across the
# instrumented code). The user's own RUSTFLAGS go last, as cargo-fuzz does.
fuzz_rustflags=(
    -Cpasses=sancov-module
    -Cllvm-args=-sanitizer-coverage-level=4
    -Cllvm-args=-sanitizer-coverage-inline-8bit-counters
    -Cllvm-args=-sanitizer-coverage-pc-table
    -Cllvm-args=-sanitizer-coverage-trace-compares
    --cfg fuzzing
    -Cllvm-args=-simplifycfg-branch-fold-threshold=0
    -Cllvm-args=-sanitizer-coverage-stack-depth
    -Cdebug-assertions
    -Ccodegen-units=1
)

cxx="${CXX:-c++}"
if ! command -v "$cxx" >/dev/null 2>&1; then
    echo "smoke: no C++ compiler ($cxx): libfuzzer-sys needs one to compile libFuzzer (apt-get install g++)" >&2
    exit 1
fi

# fuzz/Cargo.lock also pins the main crate's dependencies (not its
# dev-dependencies): a dependency added to Cargo.toml needs it updated.
if ! meta_err="$(cargo metadata --manifest-path fuzz/Cargo.toml --locked --format-version 1 2>&1 >/dev/null)"; then
    echo "$meta_err" >&2
    echo "smoke: if fuzz/Cargo.lock is out of date (a dependency of Cargo.toml changed), run" >&2
    echo "smoke: 'cargo metadata --manifest-path fuzz/Cargo.toml --format-version 1 >/dev/null' and commit fuzz/Cargo.lock" >&2
    exit 1
fi

# `--target` keeps the flags off build scripts and proc macros (they are
# not linked with libFuzzer); `--locked`: fuzz/Cargo.lock is committed.
echo "smoke: building the fuzz targets in $target_dir" >&2
RUSTFLAGS="${fuzz_rustflags[*]}${RUSTFLAGS:+ $RUSTFLAGS}" \
    cargo build --manifest-path fuzz/Cargo.toml --target "$host" --release \
    --config 'profile.release.debug="line-tables-only"' \
    --config "profile.release.opt-level=$opt_level" \
    --locked --bins --target-dir "$target_dir"

if [ "$#" -gt 0 ]; then
    targets=("$@")
else
    # Every [[bin]] of fuzz/Cargo.toml (`cargo fuzz list` without cargo-fuzz).
    mapfile -t targets < <(sed -n '/^\[\[bin\]\]/,/^name/ s/^name *= *"\(.*\)"/\1/p' fuzz/Cargo.toml)
fi
for target in "${targets[@]}"; do
    if [ ! -x "$bin_dir/$target" ]; then
        echo "smoke: no fuzz target $target (the [[bin]] names of fuzz/Cargo.toml)" >&2
        exit 1
    fi
done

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

# Smokes one target: its kept inputs, then `seconds` of libFuzzer. Messages
# go to stderr, the summary line to `log`; returns 1 when the target fails.
smoke_one() {
    local target="$1" rc=0 out dict line result execs rate rss slowest took
    local -a corpora extra kept
    seed "$target"
    corpora=("fuzz/corpus/$target")
    extra=()
    dict="$(dict_of "$target")"
    if [ -n "$dict" ]; then
        extra+=("-dict=$dict")
    fi
    echo "smoke: $target for ${seconds}s" >&2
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
            echo "smoke: the end of its output:" >&2
            tail -n 30 "$out" >&2
            echo "$target: kept inputs FAILED" >>"${log:-/dev/null}"
            rm -f "$out"
            return 1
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
        grep -E "panicked|ERROR: libFuzzer|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory" "$out" | head -n 20 >&2 || true
        # The end of the output: the stack and, for a small input, its
        # Base64 (the artifact itself stays on the machine that ran it).
        echo "smoke: the end of its output:" >&2
        tail -n 30 "$out" >&2
    fi
    line="$target: ${execs:-?} execs in ${took:-?} s (${rate:-?}/s), peak RSS ${rss:-?} MB, slowest input ${slowest:-?} s: $result"
    echo "smoke: $line" >&2
    if [ -n "$log" ]; then
        echo "$line" >>"$log"
    fi
    rm -f "$out"
    [ "$rc" -eq 0 ]
}

status=0
if [ "$jobs" -eq 1 ]; then
    for target in "${targets[@]}"; do
        smoke_one "$target" || status=1
    done
    exit "$status"
fi

# FUZZ_JOBS > 1: that many targets at once, each into its own files; their
# messages and summary lines are printed in the targets' order afterwards.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
running=0
for i in "${!targets[@]}"; do
    if [ "$running" -ge "$jobs" ]; then
        wait -n || true
        running=$((running - 1))
    fi
    (
        log="$work/$i.log"
        : >"$log"
        smoke_one "${targets[$i]}" 2>"$work/$i.err" && touch "$work/$i.ok"
    ) &
    running=$((running + 1))
done
wait || true
for i in "${!targets[@]}"; do
    cat "$work/$i.err" >&2
    if [ -n "$log" ]; then
        cat "$work/$i.log" >>"$log"
    fi
    [ -e "$work/$i.ok" ] || status=1
done
exit "$status"
