#!/usr/bin/env bash
# Whether two builds' CPU raycasters render the same pixels, bit for bit: for a change meant to leave images
# unchanged (a speed-up), with the build before it as OLD_BUILD_DIR. Not a test (it needs two builds).
# Usage: bench/cpu_bit_identity.sh OLD_BUILD_DIR NEW_BUILD_DIR
# Renders each case below with both builds to float EXR (160x160, two threads) and compares every channel with
# idiff at threshold 0. Prints one line per differing case and a summary; exits 1 if any case differs.
set -euo pipefail
old=${1:?old build dir}
new=${2:?new build dir}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenes=$root/datasets/scenes
local_scenes=$root/tests/image/scenes
small="--set image.width=160 --set image.height=160"
cases=()
for classification in post pre pre_grey preintegrated; do
    cases+=("$scenes/engine_like.json --set classification=$classification"
            "$scenes/engine_like.json --set classification=$classification --set shading=none"
            "$scenes/mni_head.json --set classification=$classification"
            "$scenes/mni_head.json --set classification=$classification --set shadows=true")
done
for function in isovalue_contours region_boundaries 2d_widgets; do
    for classification in post pre pre_grey; do
        cases+=("$scenes/engine_$function.json --set classification=$classification")
    done
done
for filter in nearest trilinear tricubic_bspline catmull_rom; do
    cases+=("$scenes/engine_like.json --set filter=$filter" "$scenes/engine_like.json --set filter=$filter --set shading=none"
            "$scenes/marschner_lobb.json --set filter=$filter")
done
for optics in absorption emission maximum_intensity; do
    cases+=("$scenes/engine_like.json --set optics=$optics" "$scenes/mni_head.json --set optics=$optics")
done
cases+=("$scenes/marschner_lobb.json --set gradient=sobel --set camera.projection=perspective --set camera.elevation=60"
        "$scenes/marschner_lobb.json --set gradient=zucker_hummel --set sampling.jitter=true"
        "$scenes/engine_like.json --set sampling.jitter=true --set shading=none"
        "$scenes/engine_like.json --set sampling.empty_space_skipping=false"
        "$scenes/engine_like.json --set sampling.step=2" "$scenes/mni_head.json --set sampling.step=2"
        "$scenes/engine_paraview_preset.json" "$scenes/default.json"
        "$scenes/mni_head.json --set shading.light=[0,0.5,1] --set shadows=true")
differing=0
n=0
render() { # BUILD OUTPUT SCENE ARGS...
    local build=$1 output=$2
    shift 2
    # shellcheck disable=SC2086
    "$build/bin/volren" render "$@" $small -o "$output" --quiet --threads 2
}
for entry in "${cases[@]}" "$local_scenes/mni_side_perspective.json" "$local_scenes/sphere_anisotropic.json"; do
    n=$((n + 1))
    # shellcheck disable=SC2086
    render "$old" "$work/old.exr" $entry
    # shellcheck disable=SC2086
    render "$new" "$work/new.exr" $entry
    if ! idiff -fail 0 -warn 0 "$work/old.exr" "$work/new.exr" >"$work/idiff.log" 2>&1; then
        echo "differs: $entry ($(grep -m1 -i 'max error' "$work/idiff.log" || true))"
        differing=$((differing + 1))
    fi
done
echo "cpu_bit_identity: $n cases, $differing differ"
[ "$differing" -eq 0 ]
