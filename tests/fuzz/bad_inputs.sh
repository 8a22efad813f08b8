#!/usr/bin/env bash
# Writes bad inputs (truncated files, oversized headers, wrong magic, bad dims and types, gzip bombs, bad paths,
# bad scenes) to a temporary directory, runs the CLI on each (volren info FILE, or volren render SCENE) and
# prints a markdown table: the command, the exit status and the exact stderr. The contract (README.md): one line
# "volren: error: ..." on stderr, nothing on stdout, a non-zero exit that is not a signal. The last column says
# whether that held; the script exits 1 when any input broke it. The temporary directory prints as $TMP.
#   tests/fuzz/bad_inputs.sh [PATH_TO_VOLREN]    (default: build/bin/volren)
# Needs python3. The table in docs/robustness.md is this script's output.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
volren=${1:-$here/../../build/bin/volren}
[[ -x $volren ]] || { echo "bad_inputs: no volren at $volren (run ./run build)" >&2; exit 2; }
volren=$(cd "$(dirname "$volren")" && pwd)/$(basename "$volren")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/volren-bad.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

python3 - "$volren" "$tmp" <<'PY'
import gzip, json, os, struct, subprocess, sys, zlib

volren, tmp = sys.argv[1], sys.argv[2]
tmpb = os.fsencode(tmp)
cases = []  # (what, argv as bytes list)

def write(name, data):
    path = os.path.join(tmpb, name if isinstance(name, bytes) else name.encode())
    with open(path, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
    return path

def info(what, name, data=None, *options):
    path = os.path.join(tmpb, name.encode() if isinstance(name, str) else name)
    if data is not None:
        write(name, data)
    cases.append((what, [b"info", path, *[o.encode() for o in options]]))

def render(what, name, document=None, *options):
    path = os.path.join(tmpb, name.encode())
    if document is not None:
        write(name, document if isinstance(document, (str, bytes)) else json.dumps(document))
    cases.append((what, [b"render", path, b"-o", os.path.join(tmpb, b"out.png"), b"-q",
                         *[o.encode() for o in options]]))

def nrrd(fields, data=b"", magic="NRRD0004"):
    return (magic + "\n" + "".join(f + "\n" for f in fields) + "\n").encode() + data

u8 = ["type: uint8", "dimension: 3", "sizes: 4 3 2", "encoding: raw"]
info("NRRD truncated data (20 of 24 bytes)", "truncated.nrrd", nrrd(u8, bytes(20)))
info("NRRD header over 1 MiB without the blank line", "oversized_header.nrrd",
     b"NRRD0004\n" + b"# padding comment line\n" * 50000)
info("NRRD wrong magic", "magic.nrrd", nrrd(u8, bytes(24), magic="NRRD0009"))
info("NRRD negative sizes", "negative.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 4 -3 2"], bytes(24)))
info("NRRD 2048^3 float over --max-memory 64M", "huge.nrrd",
     nrrd(["type: float", "dimension: 3", "sizes: 2048 2048 2048", "endian: little"], bytes(8)), "--max-memory", "64M")
info("NRRD sizes overflowing 64 bits", "overflow.nrrd",
     nrrd(["type: float", "dimension: 3", "sizes: 2000000000 2000000000 2000000000", "endian: little"], bytes(8)))
info("NRRD wrong type name (double)", "double.nrrd",
     nrrd(["type: double", "dimension: 3", "sizes: 1 1 1", "endian: little"], bytes(8)))
info("NRRD wrong type name (uint32)", "uint32.nrrd",
     nrrd(["type: uint32", "dimension: 3", "sizes: 1 1 1", "endian: little"], bytes(4)))
info("NRRD gzip expanding beyond the expected 8 bytes (1 MiB of zeros)", "gzip_bomb.nrrd",
     nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2", "encoding: gzip"], gzip.compress(bytes(1 << 20), mtime=0)))
info("NRRD gzip stream cut short", "gzip_truncated.nrrd",
     nrrd(["type: uint8", "dimension: 3", "sizes: 16 16 16", "encoding: gzip"],
          gzip.compress(bytes(range(256)) * 16, mtime=0)[:-40]))
info("NRRD gzip data that is not gzip", "gzip_corrupt.nrrd",
     nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2", "encoding: gzip"], b"this is not deflate data"))
info("NRRD int16 without endian", "no_endian.nrrd", nrrd(["type: int16", "dimension: 3", "sizes: 2 2 2"], bytes(16)))
info("NRRD dimension 4", "dim4.nrrd", nrrd(["type: uint8", "dimension: 4", "sizes: 1 2 2 2"], bytes(8)))
info("NRRD detached header, data file missing", "detached.nhdr",
     nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2", "data file: missing.raw"]))
info("NRRD sheared space directions", "sheared.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2",
     "space directions: (1,0,0) (0.5,1,0) (0,0,1)"], bytes(8)))
info("NRRD empty file", "empty.nrrd", b"")
info("NRRD ascii with too few values", "ascii_short.nrrd",
     nrrd(["type: float", "dimension: 3", "sizes: 2 2 2", "encoding: ascii"], b"1 2 3\n"))
info("NRRD NaN spacing", "nan_spacing.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2", "spacings: 1 nan 1"],
     bytes(8)))

def mha(fields, data=b""):
    return "".join(f + "\n" for f in fields).encode() + data

mbase = ["ObjectType = Image", "NDims = 3", "DimSize = 4 3 2", "ElementType = MET_UCHAR"]
info("MetaImage truncated data", "truncated.mha", mha(mbase + ["ElementDataFile = LOCAL"], bytes(20)))
info("MetaImage wrong type name (MET_DOUBLE)", "double.mha",
     mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_DOUBLE", "ElementDataFile = LOCAL"], bytes(8)))
info("MetaImage NDims 2", "ndims2.mha",
     mha(["NDims = 2", "DimSize = 4 3", "ElementType = MET_UCHAR", "ElementDataFile = LOCAL"], bytes(12)))
info("MetaImage negative DimSize", "negative.mha",
     mha(["NDims = 3", "DimSize = 4 -3 2", "ElementType = MET_UCHAR", "ElementDataFile = LOCAL"], bytes(24)))
info("MetaImage 512^3 over --max-memory 1M", "huge.mha",
     mha(["NDims = 3", "DimSize = 512 512 512", "ElementType = MET_UCHAR", "ElementDataFile = LOCAL"], bytes(8)),
     "--max-memory", "1M")
info("MetaImage zlib data expanding beyond the expected 8 bytes", "zlib_bomb.mha",
     mha(["NDims = 3", "DimSize = 2 2 2", "ElementType = MET_UCHAR", "CompressedData = True",
          "ElementDataFile = LOCAL"], zlib.compress(bytes(1 << 20))))
info("MetaImage HeaderSize = 1e30", "headersize.mha",
     mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR", "HeaderSize = 1e30", "ElementDataFile = LOCAL"],
         b"\x01"))
info("MetaImage without ElementDataFile", "no_datafile.mha", mha(["NDims = 3", "DimSize = 1 1 1"]))
info("MetaImage .mhd whose data file is missing", "detached.mhd",
     mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR", "ElementDataFile = missing.raw"]))

def nifti(dims=(4, 3, 2), datatype=2, bitpix=8, ndim=3, rest=(1, 1, 1, 1), vox_offset=352.0, magic=b"n+1\0",
          data=None):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, ndim, *dims, *rest)
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<4f", h, 76, 1.0, 1.0, 1.0, 1.0)
    struct.pack_into("<f", h, 108, vox_offset)
    h[344:348] = magic
    if data is None:
        data = bytes(max(dims[0] * dims[1] * dims[2], 0) * bitpix // 8)
    return bytes(h) + b"\0\0\0\0" + data

info("NIfTI header truncated (200 of 348 bytes)", "short_header.nii", nifti()[:200])
info("NIfTI wrong magic (ni1: a .hdr/.img pair)", "magic.nii", nifti(magic=b"ni1\0"))
info("NIfTI dim[0] = 2", "dim0.nii", nifti(ndim=2))
info("NIfTI negative dim[2]", "negative.nii", nifti((4, -3, 2), data=bytes(24)))
info("NIfTI 32767^3 float32 over --max-memory 1G", "huge.nii", nifti((32767, 32767, 32767), 16, 32, data=bytes(8)),
     "--max-memory", "1G")
info("NIfTI unsupported datatype (RGB24)", "rgb.nii", nifti((1, 1, 1), 128, 24))
info("NIfTI vox_offset 1e29", "vox_offset.nii", nifti(vox_offset=1e29))
info("NIfTI dim[0] = 7 with dim[5..7] = 0", "dim5_zero.nii", nifti((2, 2, 2), ndim=7, rest=(1, 0, 0, 0)))
info("NIfTI .nii.gz truncated stream", "truncated.nii.gz", gzip.compress(nifti(), mtime=0)[:-30])
info("NIfTI .nii.gz holding random bytes", "garbage.nii.gz", bytes((i * 37) % 251 for i in range(600)))
info("VTI that is not XML", "not_xml.vti", b"\x00\x01binary junk")
info("VTI WholeExtent 0 4095 x3 over --max-memory 1G", "huge.vti",
     '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="0.1"><ImageData WholeExtent="0 4095 0 4095 0 4095" '
     'Origin="0 0 0" Spacing="1 1 1"><Piece Extent="0 4095 0 4095 0 4095"><PointData Scalars="s">'
     '<DataArray type="Float32" Name="s" format="ascii">0</DataArray></PointData></Piece></ImageData></VTKFile>\n',
     "--max-memory", "1G")
info("unknown extension", "volume.xyz", b"data")
info("missing file", "does_not_exist.nrrd")
info("non-UTF-8 path (bytes ff fe), truncated NRRD", b"bad-\xff\xfe.nrrd", nrrd(u8, bytes(3)))
info("non-UTF-8 path (bytes ff fe), missing", b"missing-\xff\xfe.nii")
os.makedirs(os.path.join(tmp, "empty_dir"), exist_ok=True)
write("empty_dir/readme.txt", "not DICOM")
info("directory without DICOM files", "empty_dir")
info("--max-memory that is not a size", "truncated.nrrd", None, "--max-memory", "lots")

tf = {"points": [{"value": 0, "alpha": 0}, {"value": 255, "rgb": [1, 1, 1], "alpha": 1}]}
sphere = {"generate": "sphere", "dims": [8, 8, 8]}
render("scene: invalid JSON", "invalid.json", '{"volume": {"generate": "sphere"}, ')
render("scene: value of the wrong type (sampling.step is a string)", "wrong_type.json",
       {"volume": sphere, "transfer_function": tf, "sampling": {"step": "fine"}})
render("scene: image.width not an integer", "width.json",
       {"volume": sphere, "transfer_function": tf, "image": {"width": 1.5}})
render("scene: unknown key", "unknown_key.json", {"volume": sphere, "transfer_function": tf, "colour": "red"})
render("scene: missing volume file", "missing_volume.json", {"volume": {"path": "nothing.nrrd"}, "transfer_function": tf})
write("small.raw", bytes(100))
render("scene: raw file of the wrong size", "raw_size.json",
       {"volume": {"raw": "small.raw", "dims": [4, 4, 4], "type": "uint16"}, "transfer_function": tf})
render("scene: raw path is a directory", "raw_dir.json",
       {"volume": {"raw": "empty_dir", "dims": [4, 4, 4]}, "transfer_function": tf})
render("scene: --set image.width=0", "ok.json", {"volume": sphere, "transfer_function": tf}, "--set", "image.width=0")
render("scene: --set past the end of an array", "ok.json", None, "--set", "transfer_function.points.7.alpha=1")
render("scene: generated 1024^3 over --max-memory 16M", "big_generate.json",
       {"volume": {"generate": "sphere", "dims": [1024, 1024, 1024]}, "transfer_function": tf}, "--max-memory", "16M")
render("scene: generator at its default dims (256x256x110) over --max-memory 1M", "default_generate.json",
       {"volume": {"generate": "engine_like"}, "transfer_function": tf}, "--max-memory", "1M")
render("scene: top level is an array", "array.json", [1, 2, 3])
render("scene: file missing", "no_such_scene.json")
render("scene: empty file", "empty.json", "")
render("scene: transfer function points out of order", "unsorted.json",
       {"volume": sphere, "transfer_function": {"points": [{"value": 5}, {"value": 1}]}})
render("scene: camera position equal to look_at", "camera.json", {"volume": sphere, "transfer_function": tf,
       "camera": {"position": [1, 1, 1], "look_at": [1, 1, 1], "height": 2}})
render("scene: invalid UTF-8 inside a string", "utf8.json",
       b'{"volume": {"generate": "sph\xff\xfere"}, "transfer_function": {"points": [{"value": 0}]}}')
render("scene: newline inside a string (\\n escape)", "newline.json",
       '{"volume": {"generate": "sp\\nhere"}, "transfer_function": {"points": [{"value": 0}]}}')
render("scene: number too large for a double", "huge_number.json", '{"volume": {"generate": "sphere"}, "x": 1e999}')

def show(data):
    # The stderr text as printed, with the temp dir as $TMP, non-UTF-8 bytes as \xNN and | escaped for markdown.
    text = data.replace(tmpb, b"$TMP").decode("utf-8", "backslashreplace")
    return text.replace("|", "\\|").replace("`", "'")

print("| # | input | command | exit | stderr | one line, exit != 0 |")
print("| ---: | --- | --- | ---: | --- | --- |")
broken = 0
for n, (what, args) in enumerate(cases, 1):
    result = subprocess.run([os.fsencode(volren), *args], capture_output=True, timeout=120)
    lines = result.stderr.splitlines()
    clean = (0 < result.returncode < 128 and len(lines) == 1 and lines[0].startswith(b"volren: error: ")
             and not result.stdout)
    broken += not clean
    command = "volren " + " ".join(show(a if a.startswith(b"-") or a in (b"info", b"render") else
                                        a.replace(tmpb + b"/", b"")) for a in args if a != b"-q")
    command = command.replace(" -o out.png", "")
    print("| %d | %s | `%s` | %d | %s | %s |" % (n, what, command, result.returncode,
          "<br>".join("`%s`" % show(l) for l in lines) or "(none)", "yes" if clean else "**NO**"))
sys.exit(1 if broken else 0)
PY
