#!/usr/bin/env bash
# What cropping and clipping cost per frame (issue 18) on the MNI head at 512x512, 2 threads, post, shaded: the
# frame without a cut, with a crop box around the whole volume plus one clip plane beside it (seven half-spaces
# tested per ray, nothing cut away: the same samples, so the difference is the test itself), and with a real cut
# (a crop box and an oblique plane). Rounds alternate; each prints the median of --repeat 5 frames and the counts.
# Usage: bench/cut_cost.sh BUILD_DIR [ROUNDS]   (./run bench cut_cost)
set -euo pipefail
build=${1:?build dir}
rounds=${2:-3}
root=$(cd "$(dirname "$0")/.." && pwd)
volren=$build/bin/volren
out=$(mktemp --suffix .png)
trap 'rm -f "$out"' EXIT
scene=$root/datasets/scenes/mni_head.json
untouched=(--set 'crop={"min":[-200,-200,-200],"max":[200,200,200]}'
           --set 'clip_planes=[{"point":[0,0,-150],"normal":[0,0,1]}]')
cut=(--set 'crop={"min":[-100,-40,-80],"max":[100,120,90]}'
     --set 'clip_planes=[{"point":[0,0,10],"normal":[0.3,-1,-0.5]}]')
frame() {  # median frame seconds, samples
    "$volren" render "$scene" -o "$out" --stats --quiet --repeat 5 --threads 2 "$@" |
        python3 -c 'import json,sys,statistics; s=json.load(sys.stdin); print("%.4f %d" % (statistics.median(s["frame_seconds"]), s["samples"]))'
}
echo "| round | no cut (s, samples) | 7 half-spaces, nothing cut (s, samples) | crop + oblique plane (s, samples) |"
echo "| --- | --- | --- | --- |"
for round in $(seq "$rounds"); do
    echo "| $round | $(frame) | $(frame "${untouched[@]}") | $(frame "${cut[@]}") |"
done
