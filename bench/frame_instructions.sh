#!/usr/bin/env bash
# Instructions per frame and per set-up, counted by callgrind (repeatable, unlike wall time on a shared machine).
# Usage: bench/frame_instructions.sh BUILD_DIR SCENE [--set key=value ...]
# Runs `volren render` under callgrind with --repeat 1 and --repeat 3 on one thread; the halved difference is one
# frame's instructions, the rest is start-up, loading and set-up. Prints both and the top functions of a frame.
set -euo pipefail
build=${1:?build dir}
scene=${2:?scene}
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
    local repeat=$1
    shift
    valgrind --tool=callgrind --callgrind-out-file="$work/$repeat.out" "$build/bin/volren" render "$scene" \
        -o "$work/frame.png" --quiet --threads 1 --repeat "$repeat" "$@" >"$work/$repeat.log" 2>&1 ||
        { echo "frame_instructions: volren failed:" >&2; cat "$work/$repeat.log" >&2; exit 1; }
    callgrind_annotate "$work/$repeat.out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
}
one=$(run 1 "$@")
three=$(run 3 "$@")
frame=$(( (three - one) / 2 ))
echo "instructions per frame: $frame"
echo "instructions outside frames (start-up, load, set-up): $(( one - frame ))"
callgrind_annotate "$work/3.out" 2>/dev/null | sed -n '/file:function/,$p' | sed -n 3,12p | cut -c1-160
