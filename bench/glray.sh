#!/usr/bin/env bash
# glray (the GPU raycaster) beside the CPU raycaster and gl3d on the bundled scenes, at each scene's own step.
# Usage: bench/glray.sh BUILD_DIR OUT_DIR   (./run bench glray calls it with build/ and docs/)
# Writes OUT_DIR/images/glray_<scene>.png (left: the CPU image, right: glray's) and OUT_DIR/glray.csv: per scene and
# renderer the median of 3 frame times, set-up/upload time, samples taken and skipped, and the 8-bit RMSE and
# largest channel difference against the CPU image. gl3d has no early ray termination; the "glray_no_termination"
# row switches it off in glray too, for the like-for-like comparison with gl3d.
set -euo pipefail
source "$(dirname "$0")/common.sh" "$@"
csv=$out/glray.csv
echo "scene,renderer,width,height,step,seconds_median,setup_or_upload_seconds,samples,samples_skipped,rmse_vs_cpu,max_abs_vs_cpu,variant,context,gl_renderer" > "$csv"
for scene in default engine_like marschner_lobb; do
    file=$root/datasets/scenes/$scene.json
    step=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("sampling", {}).get("step", 0.5))' "$file")
    for run_name in cpu glray glray_no_termination gl3d; do
        renderer=${run_name%%_*}
        extra=()
        [[ $run_name == glray_no_termination ]] && extra=(--set sampling.early_termination=1)
        times=()
        for run in 1 2 3; do
            line=$("$volren" render "$file" -o "$work/$run_name.png" --quiet --stats --renderer "$renderer" "${extra[@]}")
            times+=("$(field "$line" seconds)")
        done
        median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
        rmse=0 max_abs=0
        if [[ $renderer != cpu ]]; then
            result=$("$compare" --reference "$work/cpu.png" --actual "$work/$run_name.png" --diff "$work/diff.png" \
                       --max-rmse 1 --max-abs 1 --pixel-threshold 1 --max-fail-fraction 1 | head -1)
            rmse=$(sed -E 's/^rmse ([0-9.]+).*/\1/' <<< "$result")
            max_abs=$(sed -E 's/.*max_abs ([0-9.]+).*/\1/' <<< "$result")
        fi
        echo "$scene,$run_name,$(field "$line" width),$(field "$line" height),$step,$median,$(field "$line" setup_seconds),$(field "$line" samples),$(field "$line" samples_skipped),$rmse,$max_abs,\"$(field "$line" gl.variant)\",\"$(field "$line" gl.context)\",\"$(field "$line" gl.gl_renderer)\"" >> "$csv"
    done
    oiiotool "$work/cpu.png" "$work/glray.png" --mosaic:pad=4 2x1 -o "$out/images/glray_$scene.png"
done
echo "wrote $csv and $out/images/glray_*.png ($(uname -n), $(date -u +%F), commit $(git -C "$root" rev-parse --short HEAD))"
cat "$csv"
