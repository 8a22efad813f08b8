#!/usr/bin/env python3
"""Writes the DICOM interoperability cases into OUT with pydicom, GDCM's Python binding and numpy, independent
of volren, and OUT/manifest.json saying what each case holds (what dicom_interop_test checks volren against).

Every image holds the stored value 3i + 5j + 7k + BASE at column i, row j of the slice of rank k (ranks counted
along the slice normal, row x column cosine); the files are written in a shuffled order and under names that do
not sort by position, so a reader that trusts file order or names shows up. Spacing differs on every axis.

Usage: make_dicom_series.py OUT. Exit 77 (ctest's skip code) with OUT/skipped.txt when a module is missing.
"""

import json
import math
import os
import random
import shutil
import sys

OUT = sys.argv[1]
shutil.rmtree(OUT, ignore_errors=True)
os.makedirs(OUT)

try:
    import numpy as np
    import pydicom
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.sequence import Sequence
    from pydicom.uid import ExplicitVRLittleEndian, ExplicitVRBigEndian, DeflatedExplicitVRLittleEndian
    import gdcm
except ImportError as error:
    with open(os.path.join(OUT, "skipped.txt"), "w") as f:
        f.write(f"python module missing: {error.name} (Debian: python3-numpy, python3-pydicom, python3-gdcm)\n")
    print(f"SKIPPED: python module missing: {error.name}")
    sys.exit(77)

NX, NY, NZ = 7, 6, 5  # columns, rows, slices: all different, so a swapped axis changes dims
BASE = 100
CT_IMAGE = "1.2.840.10008.5.1.4.1.1.2"
ENHANCED_CT_IMAGE = "1.2.840.10008.5.1.4.1.1.2.1"
UID_ROOT = "1.2.826.0.1.3680043.9.7433."  # an arbitrary root for test UIDs
random.seed(20)
uid_counter = [0]


def new_uid():
    uid_counter[0] += 1
    return UID_ROOT + str(uid_counter[0])


def ds_text(value):
    """A Decimal String value (PS3.5 6.2: at most 16 characters)."""
    text = repr(float(value))
    if len(text) > 16:
        text = f"{value:.10g}"
    return text


def rotation(axis, degrees):
    """Rodrigues' rotation matrix about a unit axis."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    t = math.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * (k @ k)


def stored_slice(k, offset=0, nx=NX, ny=NY):
    j, i = np.mgrid[0:ny, 0:nx]
    return 3 * i + 5 * j + 7 * k + BASE + offset


def base_dataset(sop_class, series_uid, rows, columns):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = new_uid()
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    meta.ImplementationClassUID = UID_ROOT + "0"
    ds = Dataset()
    ds.file_meta = meta
    ds.is_little_endian = True
    ds.is_implicit_VR = False
    ds.SOPClassUID = sop_class
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.StudyInstanceUID = UID_ROOT + "1000"
    ds.SeriesInstanceUID = series_uid
    ds.Modality = "CT"
    ds.PatientName = "Interop^Test"
    ds.PatientID = "volren"
    ds.Rows = rows
    ds.Columns = columns
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    return ds


def set_pixels(ds, values, signed, bits_stored, big_endian=False):
    ds.BitsAllocated = 16
    ds.BitsStored = bits_stored
    ds.HighBit = bits_stored - 1
    ds.PixelRepresentation = 1 if signed else 0
    dtype = (">" if big_endian else "<") + ("i2" if signed else "u2")
    ds.PixelData = np.ascontiguousarray(values).astype(dtype).tobytes()


def geometry(orientation, pixel_spacing, gap, origin, shear=(0.0, 0.0)):
    """Positions of the NZ slices by rank: origin + k*gap*normal (+ k*shear across the plane, a gantry tilt)."""
    row = np.asarray(orientation[:3], float)
    column = np.asarray(orientation[3:], float)
    normal = np.cross(row, column)
    return [list(np.asarray(origin) + k * gap * normal + k * shear[0] * row + k * shear[1] * column)
            for k in range(NZ)]


manifest = {"dims": [NX, NY, NZ], "base": BASE, "cases": {}}


def write_series(name, orientation=(1, 0, 0, 0, 1, 0), pixel_spacing=(0.7, 0.9), gap=2.5,
                 origin=(-40.5, 20.25, 100.0), slope=None, intercept=None, signed=False, offset=0, bits_stored=16,
                 shear=(0.0, 0.0), skip_ranks=(), transfer_syntax=None, description=None, series_uid=None,
                 folder=None, expect=None):
    """A series of single-frame CT images, one file per slice. pixel_spacing = (between columns x, between rows y).
    expect: {"type": ...} for a readable case, {"error": [...]} for a refusal."""
    folder = folder or name
    directory = os.path.join(OUT, folder)
    os.makedirs(directory, exist_ok=True)
    series_uid = series_uid or new_uid()
    positions = geometry(orientation, pixel_spacing, gap, origin, shear)
    ranks = [k for k in range(NZ) if k not in skip_ranks]
    order = ranks[:]
    random.shuffle(order)
    files = {}
    for number, k in enumerate(order):
        ds = base_dataset(CT_IMAGE, series_uid, NY, NX)
        if description:
            ds.SeriesDescription = description
        ds.InstanceNumber = number + 1
        ds.ImagePositionPatient = [ds_text(v) for v in positions[k]]
        ds.ImageOrientationPatient = [ds_text(v) for v in orientation]
        # PS3.3 10.7.1.3: row spacing (between rows, y) first.
        ds.PixelSpacing = [ds_text(pixel_spacing[1]), ds_text(pixel_spacing[0])]
        ds.SliceThickness = ds_text(gap)
        if slope is not None:
            ds.RescaleSlope = ds_text(slope)
            ds.RescaleIntercept = ds_text(intercept)
            ds.RescaleType = "HU"
        big_endian = transfer_syntax == "big_endian"
        set_pixels(ds, stored_slice(k, offset), signed, bits_stored, big_endian)
        # Names in neither position nor write order; series sharing a folder get their own prefix.
        file_name = ("" if folder == name else name + "_") + f"IM{(number * 7919) % 1000:04d}"
        path = os.path.join(directory, file_name)
        if transfer_syntax == "big_endian":
            ds.file_meta.TransferSyntaxUID = ExplicitVRBigEndian
            ds.is_little_endian = False
        elif transfer_syntax == "deflate":
            ds.file_meta.TransferSyntaxUID = DeflatedExplicitVRLittleEndian
        ds.save_as(path, write_like_original=False)
        if transfer_syntax in GDCM_SYNTAXES:
            recompress(path, GDCM_SYNTAXES[transfer_syntax])
        files[k] = file_name
    case = {"folder": folder, "orientation": list(orientation), "pixel_spacing": list(pixel_spacing),
            "gap": gap, "positions": positions, "slope": 1.0 if slope is None else slope,
            "intercept": 0.0 if intercept is None else intercept, "offset": offset, "series_uid": series_uid,
            "files": [files.get(k, "") for k in range(NZ)]}
    case.update(expect or {})
    manifest["cases"][name] = case
    return case


GDCM_SYNTAXES = {
    "rle": gdcm.TransferSyntax.RLELossless,
    "jpeg_lossless": gdcm.TransferSyntax.JPEGLosslessProcess14_1,
    "jpeg_ls": gdcm.TransferSyntax.JPEGLSLossless,
    "jpeg2000": gdcm.TransferSyntax.JPEG2000Lossless,
}


def recompress(path, syntax):
    """Re-encodes a file's pixel data with GDCM's own codecs (as an archive's export would)."""
    reader = gdcm.ImageReader()
    reader.SetFileName(path)
    if not reader.Read():
        raise RuntimeError(f"gdcm cannot read {path}")
    change = gdcm.ImageChangeTransferSyntax()
    change.SetTransferSyntax(gdcm.TransferSyntax(syntax))
    change.SetInput(reader.GetImage())
    if not change.Change():
        raise RuntimeError(f"gdcm cannot encode {path} as {gdcm.TransferSyntax.GetTSString(syntax)}")
    writer = gdcm.ImageWriter()
    writer.SetFileName(path)
    writer.SetFile(reader.GetFile())
    writer.SetImage(change.GetOutput())
    if not writer.Write():
        raise RuntimeError(f"gdcm cannot write {path}")


# --- Orientation and placement -------------------------------------------------------------------------------
write_series("axial", expect={"type": "uint16"})
with open(os.path.join(OUT, "axial", "README.txt"), "w") as f:
    f.write("not a DICOM file: the reader must skip it\n")
# Sagittal: rows run anterior->posterior (+y in LPS), columns head->feet (-z); the normal is -x.
write_series("sagittal", orientation=(0, 1, 0, 0, 0, -1), pixel_spacing=(0.8, 1.1), gap=1.5,
             origin=(30.0, -60.0, 80.0), expect={"type": "uint16"})
# Coronal: rows right->left (+x), columns head->feet (-z); the normal is +y.
write_series("coronal", orientation=(1, 0, 0, 0, 0, -1), pixel_spacing=(0.6, 1.2), gap=3.0,
             origin=(-50.0, 10.0, 40.0), expect={"type": "uint16"})
oblique = rotation((1, 2, 3), 30.0)
write_series("oblique", orientation=tuple(oblique[:, 0]) + tuple(oblique[:, 1]), pixel_spacing=(0.75, 0.5),
             gap=1.25, origin=(12.5, -7.25, 33.0), expect={"type": "uint16"})

# --- Rescale (PS3.3 C.11.1.1.2) --------------------------------------------------------------------------------
# 12-bit CT as scanners store it, intercept -1024: Hounsfield units, int16.
write_series("ct_intercept", slope=1, intercept=-1024, bits_stored=12, expect={"type": "int16"})
write_series("ct_slope2", slope=2, intercept=-1024, bits_stored=12, expect={"type": "int16"})
# A non-integer slope (as MR and PET write): float32.
write_series("fractional_slope", slope=0.37, intercept=1.25, expect={"type": "float32"})
# Signed stored values, no rescale: int16 as stored.
write_series("signed", signed=True, offset=-150, expect={"type": "int16"})
# Stored 100..171 with slope 300: 30000..51300 exceeds int16 but fits uint16.
write_series("wide_slope", slope=300, intercept=0, expect={"type": "uint16"})

# --- Transfer syntaxes (PS3.5 Annex A), each with the CT rescale -----------------------------------------------
for syntax in ["rle", "jpeg_lossless", "jpeg_ls", "jpeg2000", "deflate", "big_endian"]:
    write_series("ts_" + syntax, slope=1, intercept=-1024, bits_stored=12, transfer_syntax=syntax,
                 expect={"type": "int16"})

# --- Refusals ----------------------------------------------------------------------------------------------------
missing = write_series("missing_slice", skip_ranks=(2,), expect={"error": ["are 5 mm apart", "2.5 mm",
                                                                         "missing slice"]})
missing["error"] += [missing["files"][1], missing["files"][3]]
write_series("gantry_tilt", shear=(0.0, 0.3), expect={"error": ["gantry-tilted", "displaced"]})

# Several series in one folder: listed by UID, description and slice count; "series" picks one.
series_a = new_uid()
series_b = new_uid()
write_series("multi_a", folder="multi_series", series_uid=series_a, description="CT soft tissue",
             expect={"type": "uint16"})
write_series("multi_b", folder="multi_series", series_uid=series_b, description="CT bone", offset=1000,
             origin=(-40.5, 20.25, 300.0), skip_ranks=(3, 4), expect={"type": "uint16"})
manifest["multi_series"] = {"folder": "multi_series",
                            "error": ["2 DICOM series", '"series": UID', series_a, '"CT soft tissue" 5 slices',
                                      series_b, '"CT bone" 3 slices']}


# An undecodable transfer syntax: MPEG-2 video (PS3.5 8.2.5) is one GDCM 3.0 knows by name but cannot decode.
def write_undecodable():
    directory = os.path.join(OUT, "undecodable")
    os.makedirs(directory)
    ds = base_dataset(CT_IMAGE, new_uid(), NY, NX)
    ds.ImagePositionPatient = ["0", "0", "0"]
    ds.ImageOrientationPatient = ["1", "0", "0", "0", "1", "0"]
    ds.PixelSpacing = ["1", "1"]
    ds.BitsAllocated = 8
    ds.BitsStored = 8
    ds.HighBit = 7
    ds.PixelRepresentation = 0
    ds.file_meta.TransferSyntaxUID = "1.2.840.10008.1.2.4.100"
    fragment = bytes(range(64))
    ds.PixelData = pydicom.encaps.encapsulate([fragment])
    ds["PixelData"].is_undefined_length = True
    ds["PixelData"].VR = "OB"
    ds.save_as(os.path.join(directory, "video.dcm"), write_like_original=False)
    manifest["undecodable"] = {"folder": "undecodable",
                               "error": ["video.dcm", "1.2.840.10008.1.2.4.100", "MPEG2", "cannot decode"]}


write_undecodable()


def write_colour():
    directory = os.path.join(OUT, "colour")
    os.makedirs(directory)
    ds = base_dataset("1.2.840.10008.5.1.4.1.1.7", new_uid(), NY, NX)  # Secondary Capture
    ds.ImagePositionPatient = ["0", "0", "0"]
    ds.ImageOrientationPatient = ["1", "0", "0", "0", "1", "0"]
    ds.SamplesPerPixel = 3
    ds.PhotometricInterpretation = "RGB"
    ds.PlanarConfiguration = 0
    ds.BitsAllocated = 8
    ds.BitsStored = 8
    ds.HighBit = 7
    ds.PixelRepresentation = 0
    ds.PixelData = bytes(NX * NY * 3)
    ds.save_as(os.path.join(directory, "rgb.dcm"), write_like_original=False)
    manifest["colour"] = {"folder": "colour", "error": ["rgb.dcm", "colour", "SamplesPerPixel 3", "RGB"]}


write_colour()


# --- An enhanced multi-frame object (Enhanced CT Image, PS3.3 A.38.1): one file, frames placed by their
# functional groups (C.7.6.16), written out of spatial order, oblique, with the rescale in the shared groups.
def write_enhanced():
    name = "enhanced"
    directory = os.path.join(OUT, name)
    os.makedirs(directory)
    turn = rotation((-2, 1, 0.5), 50.0)
    orientation = tuple(turn[:, 0]) + tuple(turn[:, 1])
    pixel_spacing, gap, origin = (0.45, 0.65), 1.75, (5.0, -15.0, 250.0)
    slope, intercept = 1, -1024
    positions = geometry(orientation, pixel_spacing, gap, origin)
    order = list(range(NZ))
    random.shuffle(order)
    ds = base_dataset(ENHANCED_CT_IMAGE, new_uid(), NY, NX)
    ds.NumberOfFrames = NZ
    ds.ImageType = ["ORIGINAL", "PRIMARY", "AXIAL", "NONE"]
    shared = Dataset()
    measures = Dataset()
    measures.PixelSpacing = [ds_text(pixel_spacing[1]), ds_text(pixel_spacing[0])]
    measures.SliceThickness = ds_text(gap)
    shared.PixelMeasuresSequence = Sequence([measures])
    plane = Dataset()
    plane.ImageOrientationPatient = [ds_text(v) for v in orientation]
    shared.PlaneOrientationSequence = Sequence([plane])
    transformation = Dataset()
    transformation.RescaleSlope = ds_text(slope)
    transformation.RescaleIntercept = ds_text(intercept)
    transformation.RescaleType = "HU"
    shared.PixelValueTransformationSequence = Sequence([transformation])
    ds.SharedFunctionalGroupsSequence = Sequence([shared])
    per_frame = []
    for k in order:
        frame = Dataset()
        position = Dataset()
        position.ImagePositionPatient = [ds_text(v) for v in positions[k]]
        frame.PlanePositionSequence = Sequence([position])
        per_frame.append(frame)
    ds.PerFrameFunctionalGroupsSequence = Sequence(per_frame)
    set_pixels(ds, np.stack([stored_slice(k) for k in order]), False, 12)
    ds.save_as(os.path.join(directory, "enhanced_ct.dcm"), write_like_original=False)
    manifest["cases"][name] = {"folder": name, "orientation": list(orientation),
                               "pixel_spacing": list(pixel_spacing), "gap": gap, "positions": positions,
                               "files": ["enhanced_ct.dcm"] * NZ, "slope": slope,
                               "intercept": intercept, "offset": 0, "type": "int16"}


write_enhanced()


# --- A classic multi-frame object (Multi-frame Grayscale Word Secondary Capture, PS3.3 A.8.4): frames in order,
# placed by the top-level position, orientation and SpacingBetweenSlices.
def write_classic_multiframe():
    name = "classic_multiframe"
    directory = os.path.join(OUT, name)
    os.makedirs(directory)
    orientation, pixel_spacing, gap, origin = (0, 1, 0, 0, 0, -1), (0.9, 0.7), 2.25, (60.0, -20.0, 15.0)
    positions = geometry(orientation, pixel_spacing, gap, origin)
    ds = base_dataset("1.2.840.10008.5.1.4.1.1.7.3", new_uid(), NY, NX)
    ds.Modality = "OT"
    ds.NumberOfFrames = NZ
    ds.ImagePositionPatient = [ds_text(v) for v in origin]
    ds.ImageOrientationPatient = [ds_text(v) for v in orientation]
    ds.PixelSpacing = [ds_text(pixel_spacing[1]), ds_text(pixel_spacing[0])]
    ds.SpacingBetweenSlices = ds_text(gap)
    set_pixels(ds, np.stack([stored_slice(k) for k in range(NZ)]), False, 16)
    ds.save_as(os.path.join(directory, "volume.dcm"), write_like_original=False)
    manifest["cases"][name] = {"folder": name, "orientation": list(orientation),
                               "pixel_spacing": list(pixel_spacing), "gap": gap, "positions": positions,
                               "files": ["volume.dcm"] * NZ, "slope": 1, "intercept": 0, "offset": 0,
                               "type": "uint16"}


write_classic_multiframe()


def write_same_anatomy_nifti():
    """The oblique series' anatomy as NIfTI, written by nibabel (an independent writer) twice: in the series' own
    voxel order with the RAS affine ITK writes from it (x_RAS = diag(-1,-1,1) x_LPS), and reoriented by nibabel
    to its closest canonical (RAS+) order, which permutes and flips the voxels. All three must render alike."""
    try:
        import nibabel as nib
    except ImportError:
        return  # the C++ case skips, naming the module
    case = manifest["cases"]["oblique"]
    row, column = np.asarray(case["orientation"][:3]), np.asarray(case["orientation"][3:])
    direction = np.column_stack([row, column, np.cross(row, column)])
    spacing = np.array([case["pixel_spacing"][0], case["pixel_spacing"][1], case["gap"]])
    affine = np.eye(4)
    affine[:3, :3] = np.diag([-1.0, -1.0, 1.0]) @ direction @ np.diag(spacing)
    affine[:3, 3] = np.diag([-1.0, -1.0, 1.0]) @ np.asarray(case["positions"][0])
    k, j, i = np.mgrid[0:NZ, 0:NY, 0:NX]
    values = (3 * i + 5 * j + 7 * k + BASE).astype(np.uint16).transpose(2, 1, 0)  # nibabel indexes [i, j, k]
    image = nib.Nifti1Image(values, affine)
    image.set_sform(affine, code=1)
    image.set_qform(affine, code=1)
    nib.save(image, os.path.join(OUT, "same_anatomy_itk_order.nii.gz"))
    nib.save(nib.as_closest_canonical(image), os.path.join(OUT, "same_anatomy_canonical.nii.gz"))
    manifest["same_anatomy"] = {"series": "oblique", "nifti": ["same_anatomy_itk_order.nii.gz",
                                                               "same_anatomy_canonical.nii.gz"]}


write_same_anatomy_nifti()

with open(os.path.join(OUT, "manifest.json"), "w") as f:
    json.dump(manifest, f, indent=1)
print(f"wrote {len(manifest['cases'])} cases into {OUT}")
