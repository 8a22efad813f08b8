#!/bin/bash
# Regenerates tests/data/dicom_series/: a 6x5x4 uint16 axial series with pixel spacing 0.5 x 0.75 mm, slice
# spacing 2 mm and first-slice position (-5, 7.5, 10). Needs Debian's libgdcm-tools (gdcmimg) and dcmtk
# (dcmodify); the test suite only needs the committed .dcm files.
#
# The voxel (i = column, j = row from the top, k = slice rank by increasing ImagePositionPatient z) holds
# 1000 + 100*k + 10*j + i, so every voxel is distinct and a test pins the orientation of all three axes.
# File names run AGAINST z (s0.dcm is the highest slice) so a reader that sorts by file name shows up.
set -euo pipefail
out="$(cd "$(dirname "$0")" && pwd)/dicom_series"
nx=6; ny=5; nz=4
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
rm -rf "$out" && mkdir -p "$out"
for ((k = 0; k < nz; ++k)); do
    n=$((nz - 1 - k))                      # file index: reversed relative to z
    pgm="$work/s$n.pgm"
    printf 'P5\n%d %d\n65535\n' "$nx" "$ny" > "$pgm"
    for ((j = 0; j < ny; ++j)); do         # PGM rows are stored top row first
        for ((i = 0; i < nx; ++i)); do
            v=$((1000 + 100 * k + 10 * j + i))
            printf "\\x$(printf %02x $((v >> 8)))\\x$(printf %02x $((v & 255)))" >> "$pgm"   # big-endian
        done
    done
    gdcmimg -i "$pgm" -o "$out/s$n.dcm"
    z=$((10 + 2 * k))
    dcmodify -nb -i "(0020,0032)=-5\\7.5\\$z" -i "(0020,0037)=1\\0\\0\\0\\1\\0" -i "(0020,0013)=$((n + 1))" \
             -i "(0028,0030)=0.75\\0.5" -i "(0018,0050)=2" -i "(0020,000E)=1.2.3.4.5" "$out/s$n.dcm"
done
ls -l "$out"
