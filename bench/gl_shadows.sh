#!/usr/bin/env bash
# Shadows on gl3d (half-angle slicing) and glray (the CPU's light volume swept on the GPU) against the CPU's on the
# default scene (the MNI head), and what they cost on each against the same render without them.
# Usage: bench/gl_shadows.sh BUILD_DIR OUT_DIR   (./run bench gl_shadows calls it with build/ and docs/)
# Writes OUT_DIR/images/effects_shadows_gl3d.png (a light on the viewer's side: cpu, gl3d; a light from behind the
# head: cpu, gl3d) and OUT_DIR/effects_gl3d.csv (per case: the median and the fastest of 7 frames, set-up (GL: the upload; glray:
# and a fixed light's light-volume sweep), slices, light buffer side, and the RMSE of the image against the CPU's
# with the same light and shadows).
set -euo pipefail
source "$(dirname "$0")/common.sh" "$@"
scene=$root/datasets/scenes/default.json
size=(--set image.width=384 --set image.height=384)
front='[0.6,0.5,0.6]'  # the light of docs/effects.md section 2: towards the viewer's side
back='[-0.9,0.2,0.4]'    # from behind the head (the half-angle slices go back to front for the eye)
csv=$out/effects_gl3d.csv
echo "case,renderer,seconds_median,seconds_min,setup_seconds,slices,light_buffer,rmse_vs_cpu" > "$csv"
# name|renderer|the CPU case it is compared with|overrides
cases=(
    "cpu_front_shadows|cpu||--set shading.light=$front --set shadows=true"
    "gl3d_front_no_shadows|gl3d||--set shading.light=$front"
    "gl3d_front_shadows_high|gl3d|cpu_front_shadows|--set shading.light=$front --set shadows=true"
    "gl3d_front_shadows_medium|gl3d||--set shading.light=$front --set shadows.quality=medium"
    "gl3d_front_shadows_low|gl3d||--set shading.light=$front --set shadows.quality=low"
    "cpu_back_shadows|cpu||--set shading.light=$back --set shadows=true"
    "gl3d_back_no_shadows|gl3d||--set shading.light=$back"
    "gl3d_back_shadows_high|gl3d|cpu_back_shadows|--set shading.light=$back --set shadows=true"
    "cpu_headlight_shadows|cpu||--set shadows=true"
    "gl3d_headlight_shadows|gl3d|cpu_headlight_shadows|--set shadows=true"
    "glray_front_no_shadows|glray||--set shading.light=$front"
    "glray_front_shadows_high|glray|cpu_front_shadows|--set shading.light=$front --set shadows=true"
    "glray_headlight_shadows|glray|cpu_headlight_shadows|--set shadows=true"
)
for entry in "${cases[@]}"; do
    IFS='|' read -r name renderer reference rest <<< "$entry"
    read -r -a overrides <<< "$rest"
    # One prepared renderer, 7 frames: --stats reports the median frame; the fastest is the least disturbed by other
    # jobs on a shared machine.
    line=$("$volren" render "$scene" -o "$work/$name.png" --quiet --stats --repeat 7 "${size[@]}" \
           --set "renderer=$renderer" "${overrides[@]}")
    median=$(field "$line" seconds)
    fastest=$(/usr/bin/python3 -c 'import json,sys; print(min(json.loads(sys.argv[1])["frame_seconds"]))' "$line")
    error=""
    if [[ -n $reference ]]; then
        error=$(idiff "$work/$reference.png" "$work/$name.png" 2>&1 | sed -n 's/.*RMS error = *\([0-9.e+-]*\).*/\1/p' || true)
    fi
    echo "$name,$renderer,$median,$fastest,$(field "$line" setup_seconds),$(field "$line" gl.slices),$(field "$line" gl.light_buffer),$error" >> "$csv"
done
oiiotool "$work"/cpu_front_shadows.png "$work"/gl3d_front_shadows_high.png "$work"/cpu_back_shadows.png \
    "$work"/gl3d_back_shadows_high.png --mosaic:pad=4 4x1 -o "$out/images/effects_shadows_gl3d.png"
echo "wrote $out/images/effects_shadows_gl3d.png and $csv"
cat "$csv"
