#!/usr/bin/env bash
# What cropping and clipping cost per frame (issue 18) on the MNI head at 512x512, 2 threads, post, shaded: the
# frame without a cut, with a crop box around the whole volume plus one clip plane beside it (seven half-spaces
# tested per ray, nothing cut away: the same samples, so the difference is the test itself), and with a real cut
# (a crop box and an oblique plane). Rounds alternate; each prints the median of --repeat 5 frames and the counts.
# Usage: bench/cut_cost.sh BUILD_DIR [ROUNDS]   (./run bench cut_cost)
set -euo pipefail
source "$(dirname "$0")/cost_common.sh" "$@"
untouched=(--set 'crop={"min":[-200,-200,-200],"max":[200,200,200]}'
           --set 'clip_planes=[{"point":[0,0,-150],"normal":[0,0,1]}]')
cut=(--set 'crop={"min":[-100,-40,-80],"max":[100,120,90]}'
     --set 'clip_planes=[{"point":[0,0,10],"normal":[0.3,-1,-0.5]}]')
frame() { measured_frame "%.4f %d" frame,samples -- "$@"; }  # median frame seconds, samples
echo "| round | no cut (s, samples) | 7 half-spaces, nothing cut (s, samples) | crop + oblique plane (s, samples) |"
echo "| --- | --- | --- | --- |"
for round in $(seq "$rounds"); do
    echo "| $round | $(frame) | $(frame "${untouched[@]}") | $(frame "${cut[@]}") |"
done
