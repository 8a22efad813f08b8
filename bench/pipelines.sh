#!/usr/bin/env bash
# The four classification pipelines on the same scene, side by side, with their --stats.
# Usage: bench/pipelines.sh BUILD_DIR OUT_DIR   (./run bench pipelines calls it with build/ and docs/)
# Writes OUT_DIR/images/pipelines_engine_like.png (the four images, left to right: pre_grey, pre, post,
# preintegrated) and OUT_DIR/pipelines_engine_like.csv (median of 3 frame times, samples, set-up split).
set -euo pipefail
build=${1:?build dir}
out=${2:?output dir}
volren=$build/bin/volren
scene=$(cd "$(dirname "$0")/.." && pwd)/datasets/scenes/engine_like.json
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out/images"
csv=$out/pipelines_engine_like.csv
echo "classification,width,height,seconds_median,setup_seconds,classify_seconds,rays,samples,samples_skipped,rays_terminated_early,threads" > "$csv"
images=()
for classification in pre_grey pre post preintegrated; do
    times=()
    for run in 1 2 3; do
        line=$("$volren" render "$scene" -o "$work/$classification.png" --quiet --stats \
                 --set classification=$classification --set image.width=384 --set image.height=384)
        times+=("$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["seconds"])' "$line")")
    done
    median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
    python3 - "$line" "$median" >> "$csv" <<'PY'
import json, sys
s = json.loads(sys.argv[1])
print(",".join(str(v) for v in [s["classification"], s["width"], s["height"], sys.argv[2], round(s["setup_seconds"], 4),
      round(s["classify_seconds"], 4), s["rays"], s["samples"], s["samples_skipped"], s["rays_terminated_early"],
      s["threads"]]))
PY
    images+=("$work/$classification.png")
done
oiiotool "${images[@]}" --mosaic:pad=4 4x1 -o "$out/images/pipelines_engine_like.png"
echo "wrote $out/images/pipelines_engine_like.png and $csv"
cat "$csv"
