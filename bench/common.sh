# Sourced by the shell benchmarks: their arguments, scratch directory and --stats reader.
# Usage in a script: source "$(dirname "$0")/common.sh" "$@"   (sets build, out, volren, compare, root, work)
build=${1:?build dir}
out=${2:?output dir}
volren=$build/bin/volren
compare=$build/bin/volren_image_compare
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out/images"

# field JSON KEY.PATH: one value of a --stats line ("" when absent), read with Debian's python3.
field() { /usr/bin/python3 -c 'import json,sys; d=json.loads(sys.argv[1]); v=d
for k in sys.argv[2].split("."): v=v.get(k, "") if isinstance(v, dict) else ""
print(v)' "$1" "$2"; }
