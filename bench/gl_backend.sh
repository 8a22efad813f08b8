#!/usr/bin/env bash
# The OpenGL renderers beside the CPU raycaster on the same scenes, and the framebuffer precision case.
# Usage: bench/gl_backend.sh BUILD_DIR OUT_DIR   (./run bench gl calls it with build/ and docs/)
# Writes OUT_DIR/images/gl_<scene>.png (left to right: cpu, gl2d, gl3d), OUT_DIR/gl_backend.csv (median of 3
# frame times, upload/set-up time, slices, RMSE against the CPU image) and OUT_DIR/gl_framebuffer.csv.
set -euo pipefail
source "$(dirname "$0")/common.sh" "$@"
csv=$out/gl_backend.csv
echo "scene,renderer,width,height,seconds_median,setup_or_upload_seconds,slices,rmse_vs_cpu,context,gl_renderer" > "$csv"
for scene in engine_like mni_head; do
    images=()
    for renderer in cpu gl2d gl3d; do
        times=()
        for run in 1 2 3; do
            line=$("$volren" render "$root/datasets/scenes/$scene.json" -o "$work/$renderer.png" --quiet --stats \
                     --renderer $renderer --set sampling.early_termination=1 --set image.width=384 --set image.height=384)
            times+=("$(field "$line" seconds)")
        done
        median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
        rmse=0
        if [[ $renderer != cpu ]]; then
            rmse=$("$compare" --reference "$work/cpu.png" --actual "$work/$renderer.png" --diff "$work/diff.png" \
                     --max-rmse 1 --max-abs 1 --pixel-threshold 1 --max-fail-fraction 1 | head -1 | sed -E 's/^rmse ([0-9.]+).*/\1/')
        fi
        echo "$scene,$renderer,384,384,$median,$(field "$line" setup_seconds),$(field "$line" gl.slices),$rmse,\"$(field "$line" gl.context)\",\"$(field "$line" gl.gl_renderer)\"" >> "$csv"
        images+=("$work/$renderer.png")
    done
    oiiotool "${images[@]}" --mosaic:pad=4 3x1 -o "$out/images/gl_$scene.png"
done
fb=$out/gl_framebuffer.csv
echo "renderer,framebuffer,value,closed_form,abs_error" > "$fb"
for framebuffer in rgba8 rgba16f rgba32f; do
    "$volren" render "$root/bench/scenes/faint_slab.json" -o "$work/faint_$framebuffer.exr" --quiet --renderer gl3d \
        --set gl.framebuffer=$framebuffer
    python3 - "$work/faint_$framebuffer.exr" "$framebuffer" >> "$fb" <<'PY'
import subprocess, sys
# The red channel's mean from oiiotool --printstats (the image is uniform).
out = subprocess.run(["oiiotool", sys.argv[1], "--printstats"], capture_output=True, text=True).stdout
mean = [l for l in out.splitlines() if "Stats Avg" in l][0].split(":")[1].split()[0]
value = float(mean)
closed = 1 - (1 - 1e-4) ** 10000
print(f"gl3d,{sys.argv[2]},{value:.6f},{closed:.6f},{abs(value - closed):.6f}")
PY
done
"$volren" render "$root/bench/scenes/faint_slab.json" -o "$work/faint_cpu.exr" --quiet
python3 - "$work/faint_cpu.exr" >> "$fb" <<'PY'
import subprocess, sys
out = subprocess.run(["oiiotool", sys.argv[1], "--printstats"], capture_output=True, text=True).stdout
value = float([l for l in out.splitlines() if "Stats Avg" in l][0].split(":")[1].split()[0])
closed = 1 - (1 - 1e-4) ** 10000
print(f"cpu,float accumulation,{value:.6f},{closed:.6f},{abs(value - closed):.6f}")
PY
echo "wrote $csv, $fb and $out/images/gl_*.png"
cat "$csv" "$fb"
