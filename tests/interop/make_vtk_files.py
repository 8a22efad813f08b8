#!/usr/bin/env python3
"""Writes VTK XML image data (.vti) with VTK's own Python writer (python3-vtk9), independent of volren, for
vtk_interop_test.cpp; and beside them manifest.json, saying what VTK itself places where.

    make_vtk_files.py OUTPUT_DIR

Each file holds uint16 values 3i + 5j + 7k + 100 as its active Scalars, written after a three-component
"gradient" array (ParaView's habit, issue 20 item 4), with a non-trivial spacing, origin and Direction. The
manifest gives, for a few voxels, the value and the world point VTK's vtkImageData.TransformIndexToPhysicalPoint
computes. VTI has no anatomical frame: volren takes VTK's world as its LPS one unchanged. Exits 77 (ctest's skip
code here) when VTK's Python module is missing, so that the cases report skipped, never passed.
"""
import json
import math
import os
import shutil
import sys

out = sys.argv[1]
shutil.rmtree(out, ignore_errors=True)
try:
    import vtk
except ImportError as error:
    print(f"make_vtk_files: {error} (install python3-vtk9)")
    sys.exit(77)
os.makedirs(out)


def rotation(axis, degrees):
    """Row-major 3x3 rotation by `degrees` about `axis` (Rodrigues), as VTK's SetDirectionMatrix takes it."""
    n = math.sqrt(sum(a * a for a in axis))
    x, y, z = (a / n for a in axis)
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return [c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s,
            y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s,
            z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]


cases = [
    ("aligned.vti", [1, 0, 0, 0, 1, 0, 0, 0, 1], "binary"),
    ("rotated.vti", rotation([1, 2, 3], 37.0), "binary"),
    ("flipped.vti", [-1, 0, 0, 0, 1, 0, 0, 0, 1], "ascii"),
    ("permuted.vti", [0, -1, 0, 1, 0, 0, 0, 0, 1], "appended"),
]
dims, spacing, origin = (7, 6, 5), (0.5, 1.25, 2.0), (10.0, -20.0, 30.0)
manifest = []
for name, direction, mode in cases:
    image = vtk.vtkImageData()
    image.SetDimensions(*dims)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    image.SetDirectionMatrix(*direction)
    count = dims[0] * dims[1] * dims[2]
    gradient = vtk.vtkFloatArray()
    gradient.SetName("gradient")
    gradient.SetNumberOfComponents(3)
    gradient.SetNumberOfTuples(count)
    values = vtk.vtkUnsignedShortArray()
    values.SetName("density")
    values.SetNumberOfTuples(count)
    for k in range(dims[2]):
        for j in range(dims[1]):
            for i in range(dims[0]):
                n = i + dims[0] * (j + dims[1] * k)
                values.SetValue(n, 3 * i + 5 * j + 7 * k + 100)
                gradient.SetTuple3(n, 3.0, 5.0, 7.0)
    image.GetPointData().AddArray(gradient)  # first in the file
    image.GetPointData().SetScalars(values)
    writer = vtk.vtkXMLImageDataWriter()
    writer.SetFileName(os.path.join(out, name))
    writer.SetInputData(image)
    {"ascii": writer.SetDataModeToAscii, "binary": writer.SetDataModeToBinary,
     "appended": writer.SetDataModeToAppended}[mode]()
    if writer.Write() != 1:
        sys.exit(f"make_vtk_files: VTK failed to write {name}")
    voxels = []
    for ijk in [(0, 0, 0), (6, 0, 0), (0, 5, 0), (0, 0, 4), (3, 2, 1), (6, 5, 4)]:
        world = [0.0, 0.0, 0.0]
        image.TransformIndexToPhysicalPoint(ijk, world)
        voxels.append({"index": list(ijk), "value": 3 * ijk[0] + 5 * ijk[1] + 7 * ijk[2] + 100, "world": world})
    manifest.append({"file": name, "dims": list(dims), "spacing": list(spacing), "voxels": voxels})
with open(os.path.join(out, "manifest.json"), "w") as file:
    json.dump(manifest, file, indent=1)
print(f"make_vtk_files: wrote {len(manifest)} files into {out}")
