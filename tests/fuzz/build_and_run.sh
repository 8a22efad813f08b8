#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan) into build-fuzz/ and runs each for SECONDS.
#   tests/fuzz/build_and_run.sh [SECONDS [TARGET...]]     (default: 60 seconds, every target)
#   tests/fuzz/build_and_run.sh --replay [TARGET...]       (CI: build, then run each target once over its seed
#                                                           corpus and regressions, -runs=0; exits 1 on a crash)
# Targets: raw nrrd metaimage nifti scene vti dicom. Each starts from a copy of tests/fuzz/corpus/TARGET (the repository's
# corpus is never written to) and runs with -max_total_time=SECONDS; up to $(nproc) targets run at a time
# (VOLREN_FUZZ_JOBS overrides). Crashing inputs are kept in build-fuzz/findings/TARGET/; replay one with
#   build-fuzz/bin/fuzz_TARGET FILE
# and, once fixed, commit it to tests/fuzz/regressions/TARGET/ (tests/core/fuzz_regression_test.cpp replays it).
# Prints a markdown table of executions and crashes per target; exits 1 when any target crashed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
replay=0
if [[ ${1:-} == --replay ]]; then
    replay=1
    shift
    set -- 1 "$@"
fi
seconds=${1:-60}
[[ $# -gt 0 ]] && shift
all_targets=(raw nrrd metaimage nifti scene vti dicom)
targets=("$@")
((${#targets[@]})) || targets=("${all_targets[@]}")
for target in "${targets[@]}"; do
    [[ " ${all_targets[*]} " == *" $target "* ]] || { echo "build_and_run: unknown target '$target' (${all_targets[*]})" >&2; exit 2; }
done
[[ $seconds =~ ^[0-9]+$ && $seconds -gt 0 ]] || { echo "build_and_run: SECONDS must be a positive integer" >&2; exit 2; }

build=${VOLREN_FUZZ_BUILD_DIR:-$root/build-fuzz}
if [[ ! -f $build/build.ninja ]]; then
    CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DVOLREN_FUZZ=ON >&2
fi
cmake --build "$build" --parallel "$(nproc)" >&2

if ((replay)); then
    # Each input once, no mutation: what keeps the targets building and the known inputs passing in CI. Leak
    # checking is off here (LeakSanitizer needs ptrace, which CI containers may forbid); fuzzing runs keep it.
    export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=0}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
    status=0
    for target in "${targets[@]}"; do
        inputs=("$here/corpus/$target")
        [[ -d $here/regressions/$target ]] && inputs+=("$here/regressions/$target")
        if "$build/bin/fuzz_$target" -runs=0 -timeout=20 -rss_limit_mb=2048 "${inputs[@]}" >"$build/replay_$target.log" 2>&1
        then
            echo "build_and_run: $target: $(grep -oE 'INITED.*' "$build/replay_$target.log" | tail -1)" >&2
        else
            echo "build_and_run: $target: FAILED (see $build/replay_$target.log)" >&2
            tail -20 "$build/replay_$target.log" >&2
            status=1
        fi
    done
    exit $status
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/volren-fuzz.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# Leak checking stays on; UBSan prints the stack of the report that stopped the run.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

fuzz_one() {
    local target=$1
    local corpus=$scratch/corpus/$target artifacts=$build/findings/$target
    mkdir -p "$corpus" "$artifacts"
    cp "$here/corpus/$target/"* "$corpus/"
    local options=(-max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$artifacts/" -timeout=20
                   -rss_limit_mb=2048 -max_len=8192)
    [[ -f $here/dict/$target.dict ]] && options+=(-dict="$here/dict/$target.dict")
    "$build/bin/fuzz_$target" "${options[@]}" "$corpus" >"$scratch/$target.log" 2>&1 || true
    cp "$scratch/$target.log" "$build/findings/$target.log"
}

jobs=${VOLREN_FUZZ_JOBS:-$(nproc)}
for target in "${targets[@]}"; do
    while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
    echo "build_and_run: fuzzing $target for $seconds s" >&2
    fuzz_one "$target" &
done
wait

crashed=0
echo "| target | seconds | executions | exec/s | corpus entries (start -> end) | crashes |"
echo "| --- | ---: | ---: | ---: | --- | ---: |"
for target in "${targets[@]}"; do
    log=$build/findings/$target.log
    executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    [[ -n $executions ]] || executions=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
    per_second=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    start=$(ls "$here/corpus/$target" | wc -l)
    end=$(ls "$scratch/corpus/$target" | wc -l)
    # Artifacts of this run: libFuzzer names them crash-, leak-, oom-, timeout- followed by the input's hash.
    # (one crash can write the same unit twice: the sanitizer's report, then the abort's deadly signal).
    crashes=$(sed -n 's/^artifact_prefix=.*; Test unit written to //p' "$log" | sort -u | wc -l)
    if ((crashes > 0)); then
        crashed=1
        grep -E 'Test unit written to|^SUMMARY:' "$log" | sort -u | sed "s/^/  $target: /" >&2
    fi
    echo "| $target | $seconds | ${executions:-?} | ${per_second:-?} | $start -> $end | $crashes |"
done
exit $crashed
