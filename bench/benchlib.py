"""Shared plumbing of volren's benchmarks: run the CLI, read its images, compare them, describe the machine.

Every benchmark drives build/bin/volren (the same binary users run) with --set overrides, reads the
--stats JSON line it prints (--repeat N renders N frames with one prepared renderer and reports the median),
and writes CSV plus charts into docs/. Runs with Debian's /usr/bin/python3 (numpy, matplotlib, scikit-image,
OpenImageIO's Python module; ./run bench installs them).
"""
import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio
from skimage.metrics import structural_similarity

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "datasets", "scenes")
BENCH_SCENES = os.path.join(ROOT, "bench", "scenes")
# The two main scenes of the cost and scaling benchmarks.
MAIN_SCENES = {"engine_like": os.path.join(SCENES, "engine_like.json"),
               "mni_head": os.path.join(SCENES, "default.json")}


class Volren:
    """The CLI at build_dir/bin/volren."""

    def __init__(self, build_dir):
        self.binary = os.path.join(build_dir, "bin", "volren")
        self.peer_binary = os.path.join(build_dir, "bin", "volren_peer_vtk")
        if not os.access(self.binary, os.X_OK):
            sys.exit(f"bench: {self.binary} not found (build first: ./run build)")

    def render(self, scene, output, sets=(), repeat=3, threads=None, gl_context=None, timeout=3600, options=()):
        """Renders scene with the overrides in sets ("key.path=value") and further CLI options; returns the --stats
        dict."""
        command = [self.binary, "render", scene, "-o", output, "--stats", "--quiet", "--repeat", str(repeat),
                   *options]
        for override in sets:
            command += ["--set", override]
        if threads:
            command += ["--threads", str(threads)]
        if gl_context:
            command += ["--gl-context", gl_context]
        result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
        if result.returncode != 0:
            raise RuntimeError(f"{' '.join(command)}: {result.stderr.strip()}")
        return json.loads(result.stdout.strip().splitlines()[-1])

    def peer(self, scene, output, sets=(), mapper="fixed", repeat=3, threads=None):
        """Renders scene with VTK's mapper ("fixed" or "gpu") through bench/peer_vtk; returns its JSON line.
        Needs an X display (Debian's VTK renders through GLX)."""
        command = [self.peer_binary, scene, "-o", output, "--mapper", mapper, "--repeat", str(repeat)]
        if threads:
            command += ["--threads", str(threads)]
        for override in sets:
            command += ["--set", override]
        result = subprocess.run(command, capture_output=True, text=True, timeout=3600)
        if result.returncode != 0:
            raise RuntimeError(f"{' '.join(command)}: {result.stderr.strip()}")
        return json.loads(result.stdout.strip().splitlines()[-1])

    def has_peer(self):
        return os.access(self.peer_binary, os.X_OK) and bool(os.environ.get("DISPLAY"))

    def render_with_peak_memory(self, scene, output, sets=(), repeat=1, threads=None):
        """As render, under /usr/bin/time: also returns the peak resident set size in bytes."""
        command = ["/usr/bin/time", "-f", "peak_kib=%M", self.binary, "render", scene, "-o", output, "--stats",
                   "--quiet", "--repeat", str(repeat)]
        for override in sets:
            command += ["--set", override]
        if threads:
            command += ["--threads", str(threads)]
        result = subprocess.run(command, capture_output=True, text=True, timeout=3600)
        if result.returncode != 0:
            raise RuntimeError(f"{' '.join(command)}: {result.stderr.strip()}")
        peak = [line for line in result.stderr.splitlines() if line.startswith("peak_kib=")]
        stats = json.loads(result.stdout.strip().splitlines()[-1])
        stats["peak_bytes"] = int(peak[-1].split("=")[1]) * 1024
        return stats


def parse_arguments(doc, add_options=None):
    """BUILD_DIR DOCS_DIR [--repeat N] and any options add_options(parser) adds; doc is the script's docstring."""
    import argparse
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("build_dir")
    parser.add_argument("docs_dir")
    parser.add_argument("--repeat", type=int, default=3, help="frames per configuration (median reported)")
    if add_options:
        add_options(parser)
    return parser.parse_args()


def read_rgb(path):
    """The image's RGB as float64 H x W x 3 (an EXR keeps the renderer's float values)."""
    image = oiio.ImageInput.open(path)
    if image is None:
        raise RuntimeError(f"{path}: {oiio.geterror()}")
    pixels = image.read_image(format="float")
    image.close()
    return np.asarray(pixels, dtype=np.float64)[:, :, :3]


def compare(image, reference):
    """RMSE and maximum absolute error over all RGB values, and SSIM (Wang et al. 2004, scikit-image's
    Gaussian-weighted form, sigma 1.5, over the RGB channels) of image against reference."""
    if image.shape != reference.shape:
        raise ValueError(f"image {image.shape} and reference {reference.shape} differ in size")
    difference = image - reference
    ssim = structural_similarity(np.clip(image, 0, 1), np.clip(reference, 0, 1), channel_axis=2, data_range=1.0,
                                 gaussian_weights=True, sigma=1.5, use_sample_covariance=False)
    return {"rmse": float(np.sqrt(np.mean(difference ** 2))), "max_error": float(np.max(np.abs(difference))),
            "ssim": float(ssim)}


def git_commit():
    def git(*args):
        return subprocess.run(["git", "-C", ROOT, *args], capture_output=True, text=True).stdout.strip()
    commit = git("rev-parse", "--short=10", "HEAD") or "unknown"
    # Results the benchmarks themselves wrote into docs/ do not make the measured code uncommitted.
    changed = git("status", "--porcelain", "--untracked-files=no", "--", ".", ":!docs")
    return commit + ("+uncommitted" if changed else "")


def machine():
    """One line naming the machine, date and commit, printed beside every table."""
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    memory_gib = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30
    return (f"{model}, {os.cpu_count()} cores, {memory_gib:.0f} GiB, {platform.system()} {platform.release()}; "
            f"{datetime.date.today().isoformat()}; commit {git_commit()}")


def write_csv(path, rows, columns):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as out:
        writer = csv.DictWriter(out, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow(row)


def markdown_table(rows, columns, headers=None, formats=None):
    """A GitHub markdown table of rows (dicts) over columns; formats maps a column to a format spec."""
    headers = headers or columns
    formats = formats or {}
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    for row in rows:
        cells = []
        for column in columns:
            value = row.get(column, "")
            value = "" if value is None else value  # a value not measured is an empty cell
            spec = formats.get(column)
            cells.append(format(value, spec) if spec and value != "" and value is not None else str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def fit_exponent(xs, ys):
    """The least-squares slope of log y over log x: y ~ x^k."""
    logs = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(logs) < 2:
        return float("nan")
    lx = np.array([p[0] for p in logs])
    ly = np.array([p[1] for p in logs])
    return float(np.polyfit(lx, ly, 1)[0])


def replace_section(path, marker, content):
    """Replaces the text between <!-- begin MARKER --> and <!-- end MARKER --> in a docs page with content."""
    begin, end = f"<!-- begin {marker} -->", f"<!-- end {marker} -->"
    with open(path) as page:
        text = page.read()
    if begin not in text or end not in text:
        raise RuntimeError(f"{path}: missing the {begin} ... {end} markers")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w") as page:
        page.write(head + begin + "\n" + content.rstrip() + "\n" + end + tail)
