#!/usr/bin/env bash
# The optical models and shadows on the same scene (the default MNI head), with the cost of each from --stats.
# Usage: bench/effects.sh BUILD_DIR OUT_DIR   (./run bench effects calls it with build/ and docs/)
# Writes OUT_DIR/images/effects_models.png (emission_absorption, absorption, emission, maximum_intensity; the head
# made translucent),
# OUT_DIR/images/effects_shadows.png (directional light: shadows off, high, low; headlight shadows) and
# OUT_DIR/effects.csv (median of 3 frame times, set-up, samples, and the bytes and seconds of each stage that ran).
set -euo pipefail
build=${1:?build dir}
out=${2:?output dir}
volren=$build/bin/volren
scene=$(cd "$(dirname "$0")/.." && pwd)/datasets/scenes/default.json
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out/images"
csv=$out/effects.csv
echo "case,seconds_median,setup_seconds,samples,stages" > "$csv"
size=(--set image.width=384 --set image.height=384)
light=(--set 'shading.light=[0.6,0.5,0.6]')
# The models side by side with the head made translucent (opacity_unit_distance 400: about one optical depth through the head),
# or absorption and emission only show a silhouette of the opaque cortex. Absorption shows background * T: a white
# background, as for an x-ray. name|overrides
translucent="--set transfer_function.opacity_unit_distance=400"
cases=(
    "emission_absorption|$translucent"
    "absorption|$translucent --set optics=absorption --set image.background=[1,1,1]"
    "emission|$translucent --set optics=emission"
    "maximum_intensity|$translucent --set optics=maximum_intensity"
    "light_no_shadows|${light[*]}"
    "light_shadows_high|${light[*]} --set shadows=true"
    "light_shadows_low|${light[*]} --set shadows.quality=low"
    "headlight_shadows|--set shadows=true"
)
for entry in "${cases[@]}"; do
    name=${entry%%|*}
    read -r -a overrides <<< "${entry#*|}"
    times=()
    for run in 1 2 3; do
        line=$("$volren" render "$scene" -o "$work/$name.png" --quiet --stats "${size[@]}" "${overrides[@]}")
        times+=("$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["seconds"])' "$line")")
    done
    median=$(printf '%s\n' "${times[@]}" | sort -g | sed -n 2p)
    python3 - "$name" "$line" "$median" >> "$csv" <<'PY'
import json, sys
name, s, median = sys.argv[1], json.loads(sys.argv[2]), sys.argv[3]
stages = " ".join(f'{t["name"]}{"(frame)" if t["per_frame"] else ""}={t["bytes"]}B/{t["seconds"]:.3f}s'
                  for t in s["stages"])
print(",".join([name, median, str(round(s["setup_seconds"], 3)), str(s["samples"]), stages]))
PY
done
oiiotool "$work"/emission_absorption.png "$work"/absorption.png "$work"/emission.png "$work"/maximum_intensity.png \
    --mosaic:pad=4 4x1 -o "$out/images/effects_models.png"
oiiotool "$work"/light_no_shadows.png "$work"/light_shadows_high.png "$work"/light_shadows_low.png \
    "$work"/headlight_shadows.png --mosaic:pad=4 4x1 -o "$out/images/effects_shadows.png"
echo "wrote $out/images/effects_models.png, $out/images/effects_shadows.png and $csv"
cat "$csv"
