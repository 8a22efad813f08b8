#!/usr/bin/env bash
# Peak memory (GNU time's maximum resident set size) of rendering a 512^3 uint16 volume (256 MiB), and of refusing
# one over the --max-memory budget. Usage: bench/memory.sh BUILD_DIR   (./run bench memory)
set -euo pipefail
build=${1:?build dir}
volren=$build/bin/volren
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v /usr/bin/time >/dev/null || { echo "bench/memory.sh needs GNU time (package time)" >&2; exit 2; }
"$volren" generate sphere --dims 512 512 512 --type uint16 -o "$work/big.nrrd" >/dev/null
cat > "$work/big.json" <<'JSON'
{
  "volume": {"path": "big.nrrd"},
  "transfer_function": {"points": [{"value": 0, "rgb": [1, 1, 1], "alpha": 0}, {"value": 100, "rgb": [1, 0.7, 0.5], "alpha": 0},
                                   {"value": 200, "rgb": [1, 1, 1], "alpha": 0.8}]},
  "shading": {"model": "phong"},
  "sampling": {"step": 0.5},
  "image": {"width": 256, "height": 256}
}
JSON
peak() { /usr/bin/time -v "$@" 2>&1 >/dev/null | sed -n 's/.*Maximum resident set size (kbytes): //p'; }
echo "| classification | shading | peak RSS (MiB) |"
echo "| --- | --- | ---: |"
for classification in post pre; do
    for shading in phong none; do
        set_shading=()
        [[ $shading == none ]] && set_shading=(--set shading=none)
        kb=$(peak "$volren" render "$work/big.json" -o "$work/out.png" --quiet --threads 2 \
                 --set classification=$classification "${set_shading[@]}")
        echo "| $classification | $shading | $((kb / 1024)) |"
    done
done
kb=$(peak "$volren" render "$work/big.json" -o "$work/out.png" --quiet --max-memory 100M || true)
echo "| read in place: --max-memory 100M | phong | $((kb / 1024)) |"
kb=$(peak "$volren" --help)
echo "| baseline: volren --help | - | $((kb / 1024)) |"
