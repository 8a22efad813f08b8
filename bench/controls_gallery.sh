#!/usr/bin/env bash
# The images of docs/scene-format.md sections 19, 21 and 22 (issue 18): the MNI head cut open by a crop box and an oblique
# plane, VTK's blend modes and gradient opacity, each rendered by the CPU renderer at 256x256 into docs/images/controls_*.png (or
# OUT_DIR). Usage: bench/controls_gallery.sh BUILD_DIR [OUT_DIR]   (./run bench controls_gallery)
set -euo pipefail
build=${1:?build dir}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${2:-$root/docs/images}
mkdir -p "$out"
volren=$build/bin/volren
scene=$root/datasets/scenes/mni_head.json
size=(--set image.width=256 --set image.height=256 --quiet)
# Grey ramps over the head's values: the blend modes classify one value per ray (or a sum) with them.
grey='transfer_function={"points":[{"value":0,"rgb":[0,0,0],"alpha":0},{"value":30,"rgb":[0.2,0.2,0.2],"alpha":1},{"value":255,"rgb":[1,1,1],"alpha":1}]}'
faint='transfer_function={"points":[{"value":0,"rgb":[1,1,1],"alpha":0},{"value":255,"rgb":[1,1,1],"alpha":0.006}]}'
"$volren" render "$scene" -o "$out/controls_cut.png" "${size[@]}" \
    --set 'crop={"min":[-100,-40,-80],"max":[100,120,90]}' \
    --set 'clip_planes=[{"point":[0,0,10],"normal":[0.3,-1,-0.5]}]'
"$volren" render "$scene" -o "$out/controls_maximum_intensity.png" "${size[@]}" --set optics=maximum_intensity \
    --set "$grey" --set shading=none
"$volren" render "$scene" -o "$out/controls_average_intensity.png" "${size[@]}" --set optics=average_intensity \
    --set 'average_intensity={"range":[30,255]}' --set "$grey" --set shading=none
"$volren" render "$scene" -o "$out/controls_additive.png" "${size[@]}" --set optics=additive --set "$faint" \
    --set shading=none
"$volren" render "$scene" -o "$out/controls_isosurface.png" "${size[@]}" --set optics=isosurface \
    --set 'isosurface={"values":[60,120]}' \
    --set 'transfer_function={"points":[{"value":0,"rgb":[0.9,0.6,0.5],"alpha":0.35},{"value":90,"rgb":[0.9,0.6,0.5],"alpha":0.35},{"value":91,"rgb":[1,0.95,0.9],"alpha":1},{"value":255,"rgb":[1,0.95,0.9],"alpha":1}]}'
# Gradient opacity (section 22): one faint, uniform transfer function, without and with a factor that is 0 below a
# gradient magnitude of 20 (value per mm) and 1 from 60 on, so that the homogeneous tissue fades and the boundaries
# (cortex, ventricles) stay.
uniform='transfer_function={"points":[{"value":0,"rgb":[0.2,0.3,0.5],"alpha":0},{"value":40,"rgb":[0.9,0.7,0.6],"alpha":0.08},{"value":255,"rgb":[1,1,1],"alpha":0.08}]}'
"$volren" render "$scene" -o "$out/controls_gradient_opacity_off.png" "${size[@]}" --set "$uniform"
"$volren" render "$scene" -o "$out/controls_gradient_opacity.png" "${size[@]}" --set "$uniform" \
    --set 'gradient_opacity={"points":[{"value":20,"alpha":0},{"value":60,"alpha":1}]}'
echo "wrote $out/controls_{cut,maximum_intensity,average_intensity,additive,isosurface,gradient_opacity_off,gradient_opacity}.png"
