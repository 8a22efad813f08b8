#!/usr/bin/env python3
"""Writes NIfTI-1 and NIfTI-2 files with nibabel, an implementation independent of volren, for
nifti_interop_test.cpp; and beside them manifest.json, saying for each file what nibabel reads back from it.

    make_nifti_files.py OUTPUT_DIR

For each file the manifest holds: the expected voxel values (nibabel's get_fdata(), scaling applied), as
float64 in a .f64 file with i fastest; the index-to-world affine nibabel gives (img.affine, its get_best_affine:
sform, else qform, else pixdim) in NIfTI's RAS world, and that affine applied to a few voxels; or, for a file
volren must refuse, the words its error must hold. Exits 77 (ctest's skip code here) when nibabel or numpy is
missing, so that the suite reports the interoperability tests skipped, never passed.
"""
import gzip
import json
import os
import shutil
import struct
import sys

out = sys.argv[1]
# Files from an earlier run must not stand in for this one's (say, after nibabel was removed).
shutil.rmtree(out, ignore_errors=True)

try:
    import numpy as np
    import nibabel as nib
except ImportError as error:  # the skip the C++ test reports
    print(f"make_nifti_files: {error} (install python3-nibabel and python3-numpy)")
    sys.exit(77)

os.makedirs(out)
files = []


def rotation(axis, degrees):
    """The rotation by `degrees` about a unit `axis` (Rodrigues' formula)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    angle = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def affine(matrix, translation):
    result = np.eye(4)
    result[:3, :3] = matrix
    result[:3, 3] = translation
    return result


def ramp(shape, dtype, frames=1):
    """3i + 5j + 7k (+ 100 t for frame t): every voxel distinct, so a flipped or swapped axis shows."""
    i, j, k = np.meshgrid(*(np.arange(n) for n in shape), indexing="ij")
    base = 3 * i + 5 * j + 7 * k + 1
    data = np.stack([base + 100 * t for t in range(frames)], axis=-1) if frames > 1 else base
    return data.astype(dtype)


def patch_scaling(path, version, endianness, slope, inter):
    """nibabel chooses scl_slope/scl_inter itself on writing, so the chosen ones are written into the header
    afterwards (nifti1.h offsets 112/116 as float32; nifti2.h 176/184 as float64), then read back by nibabel."""
    with open(path, "r+b") as f:
        if version == 1:
            f.seek(112)
            f.write(struct.pack(endianness + "ff", slope, inter))
        else:
            f.seek(176)
            f.write(struct.pack(endianness + "dd", slope, inter))


def add(name, data, matrix=None, *, version=1, sform=True, qform=None, qform_code=1, zooms=None, scaling=None,
        error=None, endianness="<"):
    """Writes `name` (.nii or .nii.gz) and records what nibabel reads back from it."""
    image_class = nib.Nifti1Image if version == 1 else nib.Nifti2Image
    header_class = nib.Nifti1Header if version == 1 else nib.Nifti2Header
    header = header_class(endianness=endianness)
    header.set_data_dtype(data.dtype.newbyteorder(endianness))
    image = image_class(data, None, header)
    if zooms is not None:
        image.header.set_zooms(zooms)
    image.set_sform(matrix if sform else None, 1 if sform else 0)
    if qform is not None:
        image.set_qform(qform, qform_code)
    else:
        image.set_qform(None, 0)
    plain = os.path.join(out, name[:-3] if name.endswith(".gz") else name)
    image.to_filename(plain)
    if scaling is not None:
        patch_scaling(plain, version, endianness, *scaling)
    if name.endswith(".gz"):
        with open(plain, "rb") as source, gzip.open(os.path.join(out, name), "wb") as target:
            shutil.copyfileobj(source, target)
        os.remove(plain)

    entry = {"name": name, "version": version}
    if error is not None:
        entry["error"] = error
        files.append(entry)
        return
    back = nib.load(os.path.join(out, name))  # what nibabel makes of the file it wrote
    assert back.header["sizeof_hdr"] == (348 if version == 1 else 540)
    values = np.asarray(back.get_fdata(), dtype="<f8")
    frames = values.shape[3] if values.ndim == 4 else 1
    entry["dims"] = list(values.shape[:3])
    entry["frames"] = frames
    # nibabel moves the scaling from the header to the data proxy on loading.
    entry["header"] = {"sform_code": int(back.header["sform_code"]), "qform_code": int(back.header["qform_code"]),
                       "qfac": float(back.header["pixdim"][0]), "scl_slope": float(back.dataobj.slope),
                       "scl_inter": float(back.dataobj.inter), "big_endian": back.header.endianness == ">"}
    best = back.affine  # nibabel's get_best_affine
    entry["affine_ras"] = best.tolist()
    entry["spacing"] = np.linalg.norm(best[:3, :3], axis=0).tolist()  # column norms
    corners = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), tuple(n - 1 for n in values.shape[:3]), (2, 3, 1)]
    entry["points"] = [{"ijk": list(ijk), "ras": (best @ np.array([*ijk, 1.0]))[:3].tolist()} for ijk in corners]
    entry["values"] = []
    for t in range(frames):
        frame = values[..., t] if values.ndim == 4 else values
        values_name = f"{name}.frame{t}.f64"
        frame.reshape(-1, order="F").tofile(os.path.join(out, values_name))  # i fastest
        entry["values"].append(values_name)
    files.append(entry)


shape = (6, 5, 4)
spacing = np.array([0.7, 1.3, 2.1])
origin = np.array([-10.5, 20.25, 33.0])
turn = rotation([1, 2, 3], 35)  # about an oblique axis: every matrix entry non-zero

# NIfTI-1, axis-aligned with spacing and origin: the placement an ITK or SimpleITK file has.
add("n1_aligned.nii", ramp(shape, np.int16), affine(np.diag(spacing), origin))
# Rotated sform; a different qform beside it (sform wins: nibabel's get_best_affine, nifti1.h method 3 first).
add("n1_rotated.nii.gz", ramp(shape, np.uint16), affine(turn * spacing, origin),
    qform=affine(np.diag([2.0, 2.0, 2.0]), [1, 2, 3]))
# Flipped sform (radiological x, a negative determinant), float32.
add("n1_flipped.nii", ramp(shape, np.float32) * 0.25, affine(turn.T @ np.diag([-0.7, 1.3, 2.1]), origin))
# qform only, left-handed: nibabel stores it with qfac = pixdim[0] = -1.
add("n1_qform_qfac.nii.gz", ramp(shape, np.uint8), None, sform=False,
    qform=affine(rotation([0, 0, 1], 30) @ np.diag([0.7, 1.3, -2.1]), origin))
# Scaled: stored int16 times scl_slope plus scl_inter (nifti1.h), big-endian.
add("n1_scaled_big_endian.nii", ramp(shape, np.int16), affine(np.diag(spacing), origin), scaling=(0.5, -3.0),
    endianness=">")
# Stored types volren converts to float32.
add("n1_float64.nii", ramp(shape, np.float64) / 3.0, affine(np.diag(spacing), origin))
add("n1_int8.nii", ramp(shape, np.int8) - 40, affine(np.diag(spacing), origin))
# NIfTI-2: the same fields in the 540-byte header (int64 dims, float64 affine).
add("n2_rotated.nii", ramp(shape, np.int16), affine(turn * spacing, origin), version=2)
add("n2_scaled.nii.gz", ramp(shape, np.uint8), affine(turn.T * spacing, -origin), version=2, scaling=(2.0, 1.5))
# Time series: 4D, frame t = 3i + 5j + 7k + 1 + 100t.
add("n1_series.nii.gz", ramp(shape, np.int16, frames=3), affine(turn * spacing, origin))
add("n2_series.nii", ramp(shape, np.float32, frames=3), affine(np.diag(spacing), origin), version=2)
# Sheared (a gantry tilt: j leans 10 degrees towards k): refused.
shear = np.diag(spacing)
shear[2, 1] = np.tan(np.radians(10)) * spacing[1]
add("n1_sheared.nii", ramp(shape, np.int16), affine(shear, origin), error=["n1_sheared.nii", "sheared", "resample"])
add("n2_sheared.nii.gz", ramp(shape, np.int16), affine(shear, origin), version=2,
    error=["n2_sheared.nii.gz", "sheared", "resample"])

with open(os.path.join(out, "manifest.json"), "w") as f:
    json.dump({"nibabel": nib.__version__, "files": files}, f, indent=1)
print(f"make_nifti_files: {len(files)} files in {out} (nibabel {nib.__version__})")
