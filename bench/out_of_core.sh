#!/usr/bin/env bash
# Volumes larger than the memory budget (issue 17): generated engine_like volumes of 256^3 .. 1024^3 uint16
# rendered loaded whole and read in place under --max-memory (512x512, step 0.5, 2 threads, 1 frame, unshaded and
# shaded), with the frame time, the time to first image (the whole process: load, set-up, frame) and the peak
# resident memory (GNU time); and, with BIG=1, a 2048^3 uint8 volume (8 GiB) within a 4 GiB budget.
# Usage: bench/out_of_core.sh BUILD_DIR [WORK_DIR]   (./run bench out_of_core; WORK_DIR keeps the volumes, default a
# temporary directory; they need 2.4 GiB of disk, 10.4 GiB with BIG=1)
set -euo pipefail
build=${1:?build dir}
volren=$build/bin/volren
work=${2:-}
if [[ -z $work ]]; then
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
command -v /usr/bin/time >/dev/null || { echo "bench/out_of_core.sh needs GNU time (package time)" >&2; exit 2; }
scene() {  # scene NRRD SHADING
    cat <<JSON
{
  "volume": {"path": "$1"},
  "transfer_function": {"points": [{"value": 0, "rgb": [0, 0, 0], "alpha": 0}, {"value": 60, "rgb": [0.8, 0.5, 0.3], "alpha": 0},
                                   {"value": 100, "rgb": [0.9, 0.6, 0.4], "alpha": 0.05}, {"value": 150, "rgb": [0.9, 0.6, 0.4], "alpha": 0.05},
                                   {"value": 200, "rgb": [0.7, 0.8, 1.0], "alpha": 0.8}, {"value": 255, "rgb": [1, 1, 1], "alpha": 1}]},
  "shading": $2,
  "gradient": "central",
  "sampling": {"step": 0.5, "early_termination": 0.99},
  "camera": {"azimuth": 30, "elevation": 25, "zoom": 1.2},
  "image": {"width": 512, "height": 512}
}
JSON
}
# One render: prints "wall_s peak_MiB frame_s setup_s loads evictions" (loads and evictions "-" when loaded whole).
measure() {
    local log=$work/time.log stats=$work/stats.json
    /usr/bin/time -v -o "$log" "$volren" render "$@" -o "$work/out.png" --quiet --threads 2 --stats >"$stats"
    local wall peak
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$log" | awk -F: '{ s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; print s }')
    peak=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$log")
    python3 - "$stats" "$wall" "$peak" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
b = d.get("bricks")
print(f"{float(sys.argv[2]):.2f} {int(sys.argv[3]) // 1024} {d['seconds']:.3f} {d['setup_seconds']:.3f} "
      f"{b['loads'] if b else '-'} {b['evictions'] if b else '-'}")
PY
}
echo "| volume | shading | how | --max-memory | frame (s) | time to first image (s) | set-up (s) | peak RSS (MiB) | brick loads | evictions |"
echo "| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"
row() {  # row LABEL SHADING HOW BUDGET ARGS...
    local label=$1 shading=$2 how=$3 budget=$4
    shift 4
    read -r wall peak frame setup loads evictions < <(measure "$@")
    echo "| $label | $shading | $how | $budget | $frame | $wall | $setup | $peak | $loads | $evictions |"
}
for n in 256 512 1024; do
    file=$work/engine_$n.nrrd
    [[ -f $file ]] || "$volren" generate engine_like --dims $n $n $n --type uint16 -o "$file" >/dev/null
    for shading in none phong; do
        json=$work/engine_${n}_$shading.json
        if [[ $shading == none ]]; then scene "$file" '"none"' >"$json"; else scene "$file" '{"model": "phong"}' >"$json"; fi
        # Loaded whole, shaded, a 1024^3 volume needs 2 + 4 (float) + 12 (gradients) GiB: not on a 24 GiB machine.
        if [[ ! ($n == 1024 && $shading == phong) ]]; then
            row "${n}^3 uint16" "$shading" "loaded whole" "default" "$json"
        fi
        row "${n}^3 uint16" "$shading" "read in place" "512M" "$json" --max-memory 512M --read-in-place
    done
done
if [[ ${BIG:-0} == 1 ]]; then
    file=$work/engine_2048_uint8.nrrd
    [[ -f $file ]] || "$volren" generate engine_like --dims 2048 2048 2048 --type uint8 -o "$file" >/dev/null
    scene "$file" '{"model": "phong"}' >"$work/engine_2048.json"
    row "2048^3 uint8" phong "read in place" "4G" "$work/engine_2048.json" --max-memory 4G
fi
