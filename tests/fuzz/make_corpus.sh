#!/usr/bin/env bash
# Writes the fuzz seed corpora into tests/fuzz/corpus/<target>/: small valid files of every kind each reader
# accepts, and slightly broken ones (truncated, wrong magic, bad fields, over the budget). The files are
# committed; rerun this only to regenerate them (it replaces the folders). Needs python3.
#   tests/fuzz/make_corpus.sh [OUTPUT_DIR]   (default: tests/fuzz/corpus)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/corpus}
rm -rf "$out"/{raw,nrrd,metaimage,nifti,scene}
mkdir -p "$out"/{raw,nrrd,metaimage,nifti,scene}

python3 - "$out" <<'PY'
import gzip, json, os, struct, sys, zlib

out = sys.argv[1]

def put(target, name, data):
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(out, target, name), "wb") as f:
        f.write(data)

def ramp(n, size=1, big=False, fmt=None):
    # n distinct values, packed as `fmt` (struct code) or bytes.
    if fmt is None:
        return bytes((7 * i + 1) % 256 for i in range(n))
    order = ">" if big else "<"
    if fmt == "f":
        return struct.pack(order + "%df" % n, *[i * 0.25 - 1.5 for i in range(n)])
    if fmt == "h":
        return struct.pack(order + "%dh" % n, *[300 * i - 2000 for i in range(n)])
    return struct.pack(order + "%dH" % n, *[300 * i for i in range(n)])

# ---- raw: 16 layout bytes (fuzz_driver.h: dims int16 x3, type, flags, offset uint32, spacing float32) + file.
def raw_layout(dims, type_index, flags=0, offset=0, spacing=1.0):
    return struct.pack("<3hBBIf", *dims, type_index, flags, offset, spacing)

put("raw", "valid_uint8_4x3x2", raw_layout((4, 3, 2), 0) + ramp(24))
put("raw", "valid_uint16_big_offset", raw_layout((3, 2, 2), 1, flags=1, offset=4) + b"HEAD" + ramp(12, fmt="H", big=True))
put("raw", "valid_int16", raw_layout((2, 2, 3), 2) + ramp(12, fmt="h"))
put("raw", "valid_float32_spacing", raw_layout((2, 3, 2), 3, spacing=0.5) + ramp(12, fmt="f"))
put("raw", "broken_truncated", raw_layout((4, 3, 2), 1) + ramp(20, fmt="H"))
put("raw", "broken_too_long", raw_layout((2, 2, 2), 0) + ramp(9))
put("raw", "broken_negative_dims", raw_layout((-4, 3, 2), 0) + ramp(24))
put("raw", "broken_huge_dims", raw_layout((32767, 32767, 32767), 3) + ramp(8))
put("raw", "broken_offset_past_end", raw_layout((2, 2, 2), 0, flags=2, offset=1) + ramp(8))
put("raw", "broken_nan_spacing", raw_layout((2, 2, 2), 0, spacing=float("nan")) + ramp(8))
# Under 16 bytes: no layout, nothing is loaded (neither valid nor broken).
put("raw", "short_layout", b"\x04\x00\x03")

# ---- NRRD (the driver also writes the input as data.raw beside it, for "data file: data.raw").
def nrrd(fields, data=b"", magic="NRRD0004"):
    return (magic + "\n" + "".join(f + "\n" for f in fields) + "\n").encode() + data

u8 = ["type: uint8", "dimension: 3", "sizes: 4 3 2", "encoding: raw"]
put("nrrd", "valid_uint8.nrrd", nrrd(u8, ramp(24)))
put("nrrd", "valid_uint16_big.nrrd", nrrd(["type: unsigned short", "dimension: 3", "space dimension: 3",
    "sizes: 3 2 2", "space directions: (0.5,0,0) (0,0.75,0) (0,0,2)", "space origin: (-1,2.5,10)",
    "endian: big", "encoding: raw", "# a comment", "key:=value"], ramp(12, fmt="H", big=True)))
put("nrrd", "valid_float_ascii.nrrd", nrrd(["type: float", "dimension: 3", "sizes: 2 2 2", "spacings: 1 2 3",
    "encoding: ascii"], b"0 1.5 -2 3\n4 5e2 6 7\n"))
put("nrrd", "valid_int16_gzip_byteskip.nrrd", nrrd(["type: short", "dimension: 3", "sizes: 2 3 2",
    "endian: little", "encoding: gzip", "byte skip: 3"], gzip.compress(b"abc" + ramp(12, fmt="h"), mtime=0)))
put("nrrd", "valid_detached_byteskip_end.nhdr", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2",
    "encoding: raw", "data file: data.raw", "byte skip: -1"]) + ramp(8))
put("nrrd", "valid_detached_lineskip.nhdr", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 1",
    "encoding: ascii", "line skip: 7", "data file: data.raw"]) + b"1 2 3 4\n")
put("nrrd", "broken_truncated.nrrd", nrrd(u8, ramp(20)))
put("nrrd", "broken_magic.nrrd", nrrd(u8, ramp(24), magic="NRRD0009"))
put("nrrd", "broken_type_double.nrrd", nrrd(["type: double", "dimension: 3", "sizes: 1 1 1", "endian: little"],
    b"\0" * 8))
put("nrrd", "broken_dimension_4.nrrd", nrrd(["type: uint8", "dimension: 4", "sizes: 1 2 2 2"], ramp(8)))
put("nrrd", "broken_negative_sizes.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 4 -3 2"], ramp(24)))
put("nrrd", "broken_huge_sizes.nrrd", nrrd(["type: float", "dimension: 3", "sizes: 2000000000 2000000000 4",
    "endian: little"], ramp(8)))
put("nrrd", "broken_gzip_too_long.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2",
    "encoding: gzip"], gzip.compress(b"\0" * 4096, mtime=0)))
put("nrrd", "valid_rotated.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2",
    "space directions: (0,1,0) (1,0,0) (0,0,1)"], ramp(8)))
put("nrrd", "broken_sheared.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 2 2 2",
    "space directions: (1,0,0) (0.5,1,0) (0,0,1)"], ramp(8)))
put("nrrd", "broken_missing_endian.nrrd", nrrd(["type: int16", "dimension: 3", "sizes: 2 2 2"], ramp(8, fmt="h")))
put("nrrd", "broken_no_blank_line.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\n")
put("nrrd", "broken_bzip2.nrrd", nrrd(["type: uint8", "dimension: 3", "sizes: 1 1 1", "encoding: bzip2"], b"x"))
put("nrrd", "broken_data_file_list.nhdr", nrrd(["type: uint8", "dimension: 3", "sizes: 1 1 1",
    "data file: LIST"]) + b"data.raw\n")

# ---- MetaImage (the driver also writes the input as data.raw, for "ElementDataFile = data.raw").
def mha(fields, data=b""):
    return "".join(f + "\n" for f in fields).encode() + data

base = ["ObjectType = Image", "NDims = 3", "DimSize = 4 3 2", "ElementType = MET_UCHAR"]
put("metaimage", "valid_uchar.mha", mha(base + ["ElementDataFile = LOCAL"], ramp(24)))
put("metaimage", "valid_ushort_msb.mha", mha(["NDims = 3", "DimSize = 3 2 2", "ElementType = MET_USHORT",
    "BinaryDataByteOrderMSB = True", "ElementSpacing = 0.5 0.75 2", "Offset = -1 2.5 10",
    "TransformMatrix = 1 0 0 0 1 0 0 0 1", "ElementDataFile = LOCAL"], ramp(12, fmt="H", big=True)))
put("metaimage", "valid_float_headersize.mha", mha(["NDims = 3", "DimSize = 2 3 2", "ElementType = MET_FLOAT",
    "ElementSize = 1 1 1", "HeaderSize = 4", "ElementDataFile = LOCAL"], b"skip" + ramp(12, fmt="f")))
compressed = zlib.compress(ramp(12, fmt="h"))
put("metaimage", "valid_short_compressed.mha", mha(["NDims = 3", "DimSize = 2 2 3", "ElementType = MET_SHORT",
    "CompressedData = True", "CompressedDataSize = %d" % len(compressed), "ElementDataFile = LOCAL"], compressed))
put("metaimage", "valid_detached_end.mhd", mha(["NDims = 3", "DimSize = 2 2 2", "ElementType = MET_UCHAR",
    "HeaderSize = -1", "ElementDataFile = data.raw"]) + ramp(8))
put("metaimage", "broken_truncated.mha", mha(base + ["ElementDataFile = LOCAL"], ramp(20)))
put("metaimage", "broken_ndims_2.mha", mha(["NDims = 2", "DimSize = 4 3", "ElementType = MET_UCHAR",
    "ElementDataFile = LOCAL"], ramp(12)))
put("metaimage", "broken_negative_dimsize.mha", mha(["NDims = 3", "DimSize = 4 -3 2", "ElementType = MET_UCHAR",
    "ElementDataFile = LOCAL"], ramp(24)))
put("metaimage", "broken_huge_dimsize.mha", mha(["NDims = 3", "DimSize = 2048 2048 2048", "ElementType = MET_FLOAT",
    "ElementDataFile = LOCAL"], ramp(8)))
put("metaimage", "broken_met_double.mha", mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_DOUBLE",
    "ElementDataFile = LOCAL"], b"\0" * 8))
put("metaimage", "broken_compressed_truncated.mha", mha(["NDims = 3", "DimSize = 2 2 3", "ElementType = MET_SHORT",
    "CompressedData = True", "ElementDataFile = LOCAL"], compressed[:-6]))
put("metaimage", "valid_rotated.mha", mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR",
    "TransformMatrix = 0 1 0 1 0 0 0 0 1", "ElementDataFile = LOCAL"], b"\1"))
put("metaimage", "broken_sheared.mha", mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR",
    "TransformMatrix = 1 0 0 0.5 1 0 0 0 1", "ElementDataFile = LOCAL"], b"\1"))
put("metaimage", "broken_ascii.mha", mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR",
    "BinaryData = False", "ElementDataFile = LOCAL"], b"1"))
put("metaimage", "broken_no_datafile.mha", mha(["NDims = 3", "DimSize = 1 1 1"]))
put("metaimage", "broken_missing_datafile.mhd", mha(["NDims = 3", "DimSize = 1 1 1", "ElementType = MET_UCHAR",
    "ElementDataFile = missing.raw"]))

# ---- NIfTI-1: a 348-byte header (nifti1.h), 4 bytes of extension flag, then the voxels at vox_offset 352.
def nifti(dims=(4, 3, 2), datatype=2, bitpix=8, data=None, ndim=3, extra=(), pixdim=(1.0, 1.0, 1.0, 1.0),
          vox_offset=352.0, slope=0.0, inter=0.0, qform=0, sform=0, quatern=(0.0, 0.0, 0.0), qoffset=(0.0, 0.0, 0.0),
          srow=None, magic=b"n+1\0", big=False):
    o = ">" if big else "<"
    h = bytearray(348)
    struct.pack_into(o + "i", h, 0, 348)
    dim = [ndim, *dims, 1, 1, 1, 1]
    for i, v in enumerate(extra):
        dim[4 + i] = v
    struct.pack_into(o + "8h", h, 40, *dim[:8])
    struct.pack_into(o + "hh", h, 70, datatype, bitpix)
    struct.pack_into(o + "8f", h, 76, *pixdim, 0, 0, 0, 0)
    struct.pack_into(o + "fff", h, 108, vox_offset, slope, inter)
    struct.pack_into(o + "hh", h, 252, qform, sform)
    struct.pack_into(o + "6f", h, 256, *quatern, *qoffset)
    if srow is None:
        srow = [pixdim[1], 0, 0, 0, 0, pixdim[2], 0, 0, 0, 0, pixdim[3], 0]
    struct.pack_into(o + "12f", h, 280, *srow)
    h[344:348] = magic
    if data is None:
        n = dims[0] * dims[1] * dims[2]
        data = {2: ramp(n), 4: ramp(n, fmt="h", big=big), 512: ramp(n, fmt="H", big=big),
                16: ramp(n, fmt="f", big=big)}.get(datatype, b"\0" * (n * bitpix // 8))
    return bytes(h) + b"\0\0\0\0" + data

put("nifti", "valid_uint8.nii", nifti())
put("nifti", "valid_int16_big_qform.nii", nifti((3, 2, 2), 4, 16, big=True, qform=1, qoffset=(-1.0, 2.5, 10.0),
    pixdim=(1.0, 0.5, 0.75, 2.0)))
put("nifti", "valid_float32_scaled_sform.nii", nifti((2, 3, 2), 16, 32, slope=2.0, inter=-1.0, sform=2,
    srow=[1, 0, 0, -98, 0, 1, 0, -134, 0, 0, 1, -72]))
put("nifti", "valid_uint16_flipped_qfac.nii", nifti((2, 2, 2), 512, 16, pixdim=(-1.0, 1.0, 1.0, 1.0), qform=1))
put("nifti", "valid_int8_dim4.nii", nifti((2, 2, 2), 256, 8, ndim=4, data=ramp(8)))
put("nifti", "valid_uint8_dim7.nii", nifti((2, 2, 2), ndim=7, data=ramp(8)))
put("nifti", "valid_uint8.nii.gz", gzip.compress(nifti(), mtime=0))
put("nifti", "broken_truncated_header.nii", nifti()[:200])
put("nifti", "broken_magic.nii", nifti(magic=b"ni1\0"))
put("nifti", "broken_dim0_2.nii", nifti(ndim=2))
put("nifti", "broken_negative_dim.nii", nifti((4, -3, 2), data=ramp(24)))
put("nifti", "broken_huge_dims.nii", nifti((32767, 32767, 32767), 16, 32, data=ramp(8)))
put("nifti", "broken_bitpix.nii", nifti(bitpix=16))
put("nifti", "broken_rgb24.nii", nifti((1, 1, 1), 128, 24, data=b"\0\0\0"))
put("nifti", "broken_vox_offset.nii", nifti(vox_offset=0.0))
put("nifti", "broken_truncated_data.nii", nifti()[:360])
put("nifti", "broken_time_series.nii", nifti((2, 2, 2), ndim=4, extra=(2,), data=ramp(16)))
put("nifti", "broken_truncated.nii.gz", gzip.compress(nifti()[:362], mtime=0))
put("nifti", "broken_nan_pixdim.nii", nifti(pixdim=(1.0, float("nan"), 1.0, 1.0)))

# ---- Scenes: leading "--set key=value" lines are overrides (fuzz_driver.h), the rest is the JSON.
def scene(document, sets=()):
    return "".join("--set %s\n" % s for s in sets) + json.dumps(document, indent=1)

tf = {"type": "1d", "opacity_unit_distance": 1.0, "points": [
    {"value": 0, "rgb": [0, 0, 0], "alpha": 0}, {"value": 100, "rgb": [0.9, 0.6, 0.4], "alpha": 0.2, "step": True},
    {"value": 200, "rgb": [1, 1, 0.9], "alpha": 0.8}]}
generated = {"generate": "sphere", "dims": [8, 8, 8], "type": "uint8", "spacing": [1, 1, 2], "origin": [0, 0, 0]}
put("scene", "valid_generate.json", scene({"description": "seed", "volume": generated, "transfer_function": tf,
    "classification": "post", "shading": {"model": "phong", "ambient": 0.2, "diffuse": 0.7, "specular": 0.3,
    "shininess": 20, "light": [0, 0, 1]}, "gradient": "sobel", "filter": "catmull_rom",
    "sampling": {"step": 0.5, "early_termination": 0.99, "empty_space_skipping": True, "jitter": False},
    "camera": {"azimuth": 30, "elevation": 20, "zoom": 1.0, "projection": "perspective", "fov_y": 40},
    "image": {"width": 16, "height": 8, "background": [0, 0, 0]}, "renderer": "cpu"}))
put("scene", "valid_raw_camera.json", scene({"volume": {"raw": "a.raw", "dims": [4, 3, 2], "type": "uint16",
    "spacing": [0.5, 0.5, 1.2], "endian": "big", "offset": 16}, "transfer_function": tf,
    "camera": {"projection": "orthographic", "position": [0, -10, 0], "look_at": [0, 0, 0], "up": [0, 0, 1],
    "height": 4}, "image": {"width": 4, "height": 4}, "shading": "none"}))
put("scene", "valid_path_2d.json", scene({"volume": {"path": "head.nii.gz"}, "transfer_function": {"type": "2d",
    "opacity_unit_distance": 2, "widgets": [{"shape": "triangle", "value": [10, 90], "gradient_magnitude": [0, 50],
    "rgb": [1, 0, 0], "alpha": 0.5}]}, "classification": "pre", "filter": "nearest",
    "gl": {"framebuffer": "rgba16f", "interpolate_slices": True}, "renderer": "gl2d"}))
put("scene", "valid_contours.json", scene({"volume": {"generate": "marschner_lobb", "dims": [6, 6, 6]},
    "transfer_function": {"type": "isovalue_contours", "surfaces": [{"value": 128, "rgb": [1, 1, 1],
    "alpha": 0.9, "width": 2}]}, "classification": "pre_grey"}))
put("scene", "valid_regions.json", scene({"volume": {"generate": "ramp", "dims": [5, 4, 3], "axis": 2},
    "transfer_function": {"type": "region_boundaries", "materials": [{"value": 0, "alpha": 0},
    {"value": 255, "rgb": [0, 1, 0], "alpha": 1}]}}))
put("scene", "valid_preintegrated_sets.json", scene({"volume": {"generate": "constant", "dims": [2, 2, 2],
    "value": 50}, "transfer_function": tf, "classification": "preintegrated",
    "preintegration": {"resolution": 64}},
    sets=("sampling.step=0.25", "camera.azimuth=90", "transfer_function.points.1.alpha=0.5", "gradient=zucker_hummel")))
put("scene", "broken_set_array_index.json", scene({"volume": generated, "transfer_function": tf},
    sets=("transfer_function.points.9.alpha=1", "shading.model=phong")))
put("scene", "broken_wrong_types.json", scene({"volume": {"generate": "sphere", "dims": [8, "8", 8]},
    "transfer_function": tf, "sampling": {"step": "fine"}, "image": {"width": 1.5}}))
put("scene", "broken_unknown_key.json", scene({"volume": generated, "transfer_function": tf, "colour": "red"}))
put("scene", "broken_out_of_range.json", scene({"volume": generated, "transfer_function": tf,
    "camera": {"elevation": 91}, "image": {"background": [2, 0, 0]}}))
put("scene", "broken_unsorted_points.json", scene({"volume": generated, "transfer_function": {"points": [
    {"value": 5, "alpha": 1}, {"value": 1, "alpha": 0}]}}))
put("scene", "broken_missing_volume.json", scene({"transfer_function": tf}))
put("scene", "broken_invalid_json.json", '{"volume": {"generate": "sphere"}, "transfer_function": {"points": [')
put("scene", "broken_huge_number.json", '{"volume": {"generate": "sphere", "dims": [1e400, 1, 1]}}')
put("scene", "broken_comments.json", '// a comment\n{"volume": /* inline */ {"raw": ""}, "transfer_function": 1}')
PY
du -sh "$out"/* | sed "s|$out/||"
