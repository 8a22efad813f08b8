#!/usr/bin/env bash
# ThreadSanitizer over the CPU renderer: builds raycaster_test, pipelines_test, determinism_test and the volren CLI
# with -fsanitize=thread into build-tsan/ (or $VOLREN_TSAN_BUILD_DIR), then runs the two unit tests and CLI
# renders of every bundled scene (datasets/scenes/*.json) at 128x128 with --threads 2 and 7.
# Clean means: every run exits 0 and no output contains "WARNING: ThreadSanitizer".
# Hooked as `./run test --tsan`. Extra arguments go to the gtest binaries (e.g. --gtest_filter=...).
# Suppressions for third-party frames only: tests/sanitizers/tsan.supp.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
TSAN_DIR=${VOLREN_TSAN_BUILD_DIR:-$ROOT/build-tsan}
flags="-fsanitize=thread -fno-omit-frame-pointer"

# Debian's libtbb.so is not instrumented: TSan cannot see the happens-before edges of TBB's task hand-off and join
# (they live inside libtbb.so), so every parallel_for would report false races. This build therefore spreads the
# work with std::thread (VOLREN_STD_THREADS, src/core/parallel.h: the same chunks, the same images), which TSan
# understands. With VOLREN_TSAN_TBB_DIR pointing at the lib/cmake/TBB of a oneTBB built with
# -DTBB_SANITIZE=thread, the run checks the TBB scheduling path instead.
tbb_arg=(-DVOLREN_STD_THREADS=ON)
[[ -n ${VOLREN_TSAN_TBB_DIR:-} ]] && tbb_arg=(-DVOLREN_STD_THREADS=OFF -DTBB_DIR="$VOLREN_TSAN_TBB_DIR")
if [[ ! -f $TSAN_DIR/build.ninja ]] || ! grep -q "VOLREN_STD_THREADS" "$TSAN_DIR/CMakeCache.txt"; then
    # No GL backend: not part of the CPU renderer, and Mesa's own threads would only add noise.
    cmake -S "$ROOT" -B "$TSAN_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOLREN_WITH_GL=OFF "${tbb_arg[@]}" \
          -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
          -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread"
fi
cmake --build "$TSAN_DIR" --parallel "$(nproc)" --target raycaster_test pipelines_test determinism_test volren

# halt_on_error=0 so one run lists every race; exitcode makes any report fail the run; second_deadlock_stack for
# readable lock-order reports.
export TSAN_OPTIONS="halt_on_error=0:exitcode=66:second_deadlock_stack=1:history_size=4:suppressions=$ROOT/tests/sanitizers/tsan.supp"
log_dir=$TSAN_DIR/tsan-logs
rm -rf "$log_dir"
mkdir -p "$log_dir"
failures=0
runs=0

run_one() {  # run_one NAME COMMAND...
    local name=$1 log=$log_dir/$1.log status=0
    shift
    runs=$((runs + 1))
    "$@" >"$log" 2>&1 || status=$?
    if ((status != 0)) || grep -q "WARNING: ThreadSanitizer" "$log"; then
        failures=$((failures + 1))
        echo "tsan: FAIL $name (exit $status, $(grep -c 'WARNING: ThreadSanitizer' "$log" || true) reports): $log" >&2
        grep -m 3 -A 12 "WARNING: ThreadSanitizer" "$log" >&2 || tail -n 20 "$log" >&2
    else
        echo "tsan: ok   $name"
    fi
}

start=$(date +%s)
run_one raycaster_test "$TSAN_DIR/bin/raycaster_test" "$@"
run_one pipelines_test "$TSAN_DIR/bin/pipelines_test" "$@"
run_one determinism_test "$TSAN_DIR/bin/determinism_test" "$@"
out_dir=$TSAN_DIR/tsan-renders
mkdir -p "$out_dir"
for scene in "$ROOT"/datasets/scenes/*.json; do
    name=$(basename "$scene" .json)
    for threads in 2 7; do
        run_one "render_${name}_t${threads}" "$TSAN_DIR/bin/volren" render "$scene" -o "$out_dir/${name}_t${threads}.png" \
            --threads "$threads" --set image.width=128 --set image.height=128 --quiet
    done
done
echo "tsan: $runs runs, $failures failed, $(($(date +%s) - start)) s (logs in $log_dir)"
((failures == 0))
