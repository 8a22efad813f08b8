# Sourced by the per-control cost benchmarks (cut_cost.sh, gradient_opacity_cost.sh): their arguments, a scratch
# image and one measured frame. Usage in a script: source "$(dirname "$0")/cost_common.sh" "$@"
# (sets build, rounds, root, volren, scene: the MNI head)
build=${1:?build dir}
rounds=${2:-3}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
volren=$build/bin/volren
scene=$root/datasets/scenes/mni_head.json
cost_image=$(mktemp --suffix .png)
trap 'rm -f "$cost_image"' EXIT

# measured_frame FORMAT FIELDS -- RENDER_ARGS...: renders the scene with --repeat 5 on 2 threads and prints FORMAT
# (Python %-format) of the named --stats fields, "frame" being the median of frame_seconds and "kernel" its name
# without the reason.
measured_frame() {
    local format=$1 fields=$2
    shift 3
    "$volren" render "$scene" -o "$cost_image" --stats --quiet --repeat 5 --threads 2 "$@" |
        python3 -c 'import json,sys,statistics
s=json.load(sys.stdin); s["frame"]=statistics.median(s["frame_seconds"]); s["kernel"]=s["kernel"].split(" (")[0]
print(sys.argv[1] % tuple(s[f] for f in sys.argv[2].split(",")))' "$format" "$fields"
}
