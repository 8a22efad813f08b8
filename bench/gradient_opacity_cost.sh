#!/usr/bin/env bash
# What gradient opacity costs per frame (issue 18) on the MNI head at 512x512, 2 threads, post, with the faint
# uniform transfer function of docs/scene-format.md section 22: unshaded and shaded, each without gradient opacity
# and with the factor 0 below |grad| 20 and 1 from 60 on. With it the scene needs gradients even unshaded (set-up),
# marches on the scalar kernel (the packet kernel does not take it: --stats names the kernel) and skips the cells
# whose gradients all lie where the factor is 0. Rounds alternate; each prints the median of --repeat 5 frames, the
# classified samples, the set-up seconds and the kernel.
# Usage: bench/gradient_opacity_cost.sh BUILD_DIR [ROUNDS]   (./run bench gradient_opacity_cost)
set -euo pipefail
source "$(dirname "$0")/cost_common.sh" "$@"
uniform='transfer_function={"points":[{"value":0,"rgb":[0.2,0.3,0.5],"alpha":0},{"value":40,"rgb":[0.9,0.7,0.6],"alpha":0.08},{"value":255,"rgb":[1,1,1],"alpha":0.08}]}'
modulated='gradient_opacity={"points":[{"value":20,"alpha":0},{"value":60,"alpha":1}]}'
frame() {  # median frame seconds, samples, set-up seconds, kernel
    measured_frame "%.4f, %d, %.3f, %s" frame,samples,setup_seconds,kernel -- --set "$uniform" "$@"
}
echo "| round | unshaded | unshaded + gradient opacity | shaded | shaded + gradient opacity |"
echo "| --- | --- | --- | --- | --- |"
for round in $(seq "$rounds"); do
    echo "| $round | $(frame --set shading=none) | $(frame --set shading=none --set "$modulated") | $(frame) | $(frame --set "$modulated") |"
done
echo "(each cell: median frame s, classified samples, set-up s, kernel)"
