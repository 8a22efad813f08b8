#!/usr/bin/env python3
"""Writes the seed corpora of the DICOM and VTI fuzz targets (and NIfTI-2 seeds for the NIfTI target) into
tests/fuzz/corpus/, from the files the interoperability suite's generators write (pydicom, GDCM, VTK, nibabel:
libraries independent of volren). Each DICOM seed packs one to three files as fuzz_driver.h's run_dicom cuts
them: a count byte, then each file's little-endian uint32 length but the last's. Names follow the corpus
convention that fuzz_regression_test replays: valid_* must load, broken_* must be refused.

    /usr/bin/python3 tests/fuzz/make_media_seeds.py
"""
import glob
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
interop = os.path.join(here, "..", "interop")
corpus = os.path.join(here, "corpus")
work = tempfile.mkdtemp()
for script, folder in [("make_dicom_series.py", "dicom"), ("make_vtk_files.py", "vtk"),
                       ("make_nifti_files.py", "nifti")]:
    subprocess.run([sys.executable, os.path.join(interop, script), os.path.join(work, folder)], check=True,
                   stdout=subprocess.DEVNULL)
dicom = os.path.join(work, "dicom")
manifest = json.load(open(os.path.join(dicom, "manifest.json")))


def pack(paths):
    data = [open(p, "rb").read() for p in paths]
    out = bytes([len(data) - 1])
    for blob in data[:-1]:
        out += struct.pack("<I", len(blob)) + blob
    return out + data[-1]


def series_files(case, count):
    c = manifest["cases"][case]
    return [os.path.join(dicom, c["folder"], name) for name in c["files"][:count]]


seeds = {
    "valid_axial_3.bin": series_files("axial", 3),
    "valid_single_slice.bin": series_files("ct_intercept", 1),
    "valid_oblique_2.bin": series_files("oblique", 2),
    "valid_rle_2.bin": series_files("ts_rle", 2),
    "valid_jpeg_lossless_2.bin": series_files("ts_jpeg_lossless", 2),
    "valid_jpeg_ls_2.bin": series_files("ts_jpeg_ls", 2),
    "valid_jpeg2000_2.bin": series_files("ts_jpeg2000", 2),
    "valid_big_endian_2.bin": series_files("ts_big_endian", 2),
    "valid_deflate_1.bin": series_files("ts_deflate", 1),
    "valid_enhanced.bin": [os.path.join(dicom, "enhanced", "enhanced_ct.dcm")],
    "valid_classic_multiframe.bin": glob.glob(os.path.join(dicom, "classic_multiframe", "*")),
    "broken_colour.bin": [os.path.join(dicom, "colour", "rgb.dcm")],
    "broken_undecodable.bin": [os.path.join(dicom, "undecodable", "video.dcm")],
    "broken_tilted_3.bin": series_files("gantry_tilt", 3),
}
out = os.path.join(corpus, "dicom")
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
for name, paths in seeds.items():
    with open(os.path.join(out, name), "wb") as f:
        f.write(pack(paths))
out = os.path.join(corpus, "vti")
shutil.rmtree(out, ignore_errors=True)
os.makedirs(out)
for path in sorted(glob.glob(os.path.join(work, "vtk", "*.vti"))):
    shutil.copy(path, os.path.join(out, "valid_" + os.path.basename(path)))
for path in sorted(glob.glob(os.path.join(work, "nifti", "n2_*"))):
    name = os.path.basename(path)
    # The 3D NIfTI-2 files only (a 4D one needs a frame the fuzz target does not choose; a sheared one is a
    # refusal the NIfTI corpus already has).
    if not (name.endswith(".nii") or name.endswith(".nii.gz")) or "sheared" in name or "series" in name:
        continue
    shutil.copy(path, os.path.join(corpus, "nifti", "valid_" + name))
shutil.rmtree(work)
print("make_media_seeds: wrote", len(seeds), "DICOM seeds and the VTI and NIfTI-2 seeds")
