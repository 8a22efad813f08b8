#!/usr/bin/python3
"""What accuracy costs in time: every method's frame time against two errors, kept apart.

Usage: bench/accuracy.py BUILD_DIR DOCS_DIR [--scenes a,b] [--repeat N]   (./run bench accuracy)

Each method (renderer, classification, filter, gradient operator, step, jitter, GL framebuffer precision and slice
count) is rendered with --repeat 3 (median frame time, set-up excluded) and compared, by RMSE, maximum absolute
error and SSIM over the RGB image, with two images:

- The scene's reference. Where the scene has a ground truth (marschner_lobb, marschner_lobb_unshaded: the same
  analytic signal generated in float on an 8x finer grid) this is the reconstruction error of the method. On the
  other scenes no ground truth exists: the reference is the scene post-classified with the Catmull-Rom cubic at
  1/16 voxel (1/32 on ramp_high_frequency), so Catmull-Rom converges to it by construction and any other filter's
  error against it is its *difference* from Catmull-Rom, not an error.
- The method's own limit: the same overrides (renderer, filter, classification, gradient, table size) with the
  step -> 0 (the scene reference's rate: 1/16 voxel, 1/32 on ramp_high_frequency), early termination and jitter off,
  float framebuffer. The error against it is the sampling error alone (the step, jitter, early termination, an
  8-bit framebuffer). gl2d without interpolated slices has no step; its limit is gl2d with interpolated slices.

Each reference and each CPU, glray and peer limit is rendered again at twice its rate: the RMSE between the two
(its convergence) is printed beside it. The slicers' (gl2d, gl3d) limits are not checked that way (a frame at
1/32 voxel takes tens of seconds on llvmpipe); instead their distance from the CPU's limit of the same method is.

Writes DOCS_DIR/accuracy_SCENE.csv, DOCS_DIR/images/accuracy_SCENE.png and accuracy_gl_SCENE.png (log-log error
against time, left against the scene's reference, right against each method's own limit; each method family a
curve, the Pareto fronts drawn) and the tables in DOCS_DIR/accuracy.md between its markers.
"""
import csv
import io
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SIZE = 256  # pixels per side: big enough for SSIM's windows, small enough for 1/32-voxel references on 2 cores
# Every method stops its rays at 1 - 1/255 opacity: the transparency lost after the cut is below 1/255 (tests/cpu),
# so early termination does not blur the comparison of the methods themselves. The reference runs to the end.
EARLY_TERMINATION = 1.0 - 1.0 / 255.0

SCENES = {
    "engine_like": {"path": os.path.join(benchlib.SCENES, "engine_like.json"), "shaded": True, "tf": "1d"},
    "mni_head": {"path": os.path.join(benchlib.SCENES, "default.json"), "shaded": True, "tf": "1d"},
    "marschner_lobb": {"path": os.path.join(benchlib.SCENES, "marschner_lobb.json"), "shaded": True, "tf": "1d",
                       # The analytic reference: the signal itself, in float, on a grid 8x finer over the same
                       # bounds ([0,40]^3), at 1/16 of the coarse voxel (1/2 of the fine one).
                       "analytic": ["volume.dims=[321,321,321]", "volume.type=float32",
                                    "volume.spacing=[0.125,0.125,0.125]"], "analytic_scale": 8},
    # The same signal unshaded, through a semi-transparent band coloured by value: the image integrates the
    # reconstructed signal itself, so the filters differ (on the shaded, opaque scene they mostly move an edge).
    "marschner_lobb_unshaded": {"path": os.path.join(benchlib.BENCH_SCENES, "marschner_lobb_unshaded.json"),
                                "shaded": False, "tf": "1d",
                                "analytic": ["volume.dims=[321,321,321]", "volume.type=float32",
                                             "volume.spacing=[0.125,0.125,0.125]"], "analytic_scale": 8},
    # Spikes narrower than a voxel: the reference needs twice the usual rate to converge as far as the others.
    "ramp_high_frequency": {"path": os.path.join(benchlib.BENCH_SCENES, "ramp_high_frequency.json"), "shaded": False,
                            "tf": "1d", "reference_rate": 32},
}


def methods(scene):
    """(family, label, overrides) for every method measured on the scene."""
    out = []
    def add(family, label, sets):
        out.append((family, label, sets))
    for step in (2, 1, 0.5, 0.25, 0.125):
        add("cpu post trilinear", f"{step}", ["renderer=cpu", "classification=post", "filter=trilinear",
                                              f"sampling.step={step}"])
    for step in (2, 1, 0.5):
        add("cpu post trilinear jitter", f"{step}", ["renderer=cpu", "classification=post", "filter=trilinear",
                                                     "sampling.jitter=true", f"sampling.step={step}"])
    for filt in ("nearest", "tricubic_bspline", "catmull_rom"):
        for step in (1, 0.5, 0.25):
            add(f"cpu post {filt}", f"{step}", ["renderer=cpu", "classification=post", f"filter={filt}",
                                                f"sampling.step={step}"])
    for classification in ("pre", "pre_grey"):
        for step in (2, 1, 0.5, 0.25):
            add(f"cpu {classification}", f"{step}", ["renderer=cpu", f"classification={classification}",
                                                     "filter=trilinear", f"sampling.step={step}"])
    for step in (2, 1, 0.5):
        add("cpu preintegrated 1024 table", f"{step}", ["renderer=cpu", "classification=preintegrated",
                                                        "filter=trilinear", "preintegration.resolution=1024",
                                                        f"sampling.step={step}"])
    for step in (2, 1, 0.5, 0.25):
        add("cpu preintegrated", f"{step}", ["renderer=cpu", "classification=preintegrated", "filter=trilinear",
                                             f"sampling.step={step}"])
    if SCENES[scene]["shaded"]:
        for gradient in ("central", "sobel", "zucker_hummel"):
            add("cpu post gradient", gradient, ["renderer=cpu", "classification=post", "filter=trilinear",
                                                f"gradient={gradient}", "sampling.step=0.5"])
    for step in (2, 1, 0.5, 0.25):
        add("gl3d rgba32f", f"{step}", ["renderer=gl3d", "classification=post", "filter=trilinear",
                                        f"sampling.step={step}"])
    for framebuffer in ("rgba8", "rgba16f"):
        add("gl3d framebuffer", framebuffer, ["renderer=gl3d", "classification=post", "filter=trilinear",
                                              f"gl.framebuffer={framebuffer}", "sampling.step=0.5"])
    for step in (1, 0.5):
        add("gl3d preintegrated", f"{step}", ["renderer=gl3d", "classification=preintegrated", "filter=trilinear",
                                              f"sampling.step={step}"])
    add("gl2d", "1", ["renderer=gl2d", "classification=post", "filter=trilinear", "sampling.step=1"])
    for step in (0.5, 0.25):
        add("gl2d interpolated", f"{step}", ["renderer=gl2d", "classification=post", "filter=trilinear",
                                             "gl.interpolate_slices=true", f"sampling.step={step}"])
    for step in (2, 1, 0.5, 0.25):
        add("glray trilinear", f"{step}", ["renderer=glray", "classification=post", "filter=trilinear",
                                           f"sampling.step={step}"])
    for step in (1, 0.5):
        add("glray tricubic_bspline", f"{step}", ["renderer=glray", "classification=post",
                                                  "filter=tricubic_bspline", f"sampling.step={step}"])
    for step in (1, 0.5):
        add("glray preintegrated", f"{step}", ["renderer=glray", "classification=preintegrated",
                                               "filter=trilinear", f"sampling.step={step}"])
    # The peers: VTK's own mappers on the same scene (bench/peer_vtk), post-classified trilinear by construction.
    for mapper, family in (("fixed", "vtkFixedPointVolumeRayCastMapper"), ("gpu", "vtkGPUVolumeRayCastMapper")):
        for step in (1, 0.5, 0.25):
            add(family, f"{step}", [f"peer={mapper}", "classification=post", "filter=trilinear",
                                    f"sampling.step={step}"])
    return out


def run_method(volren, scene_path, output, sets, repeat):
    """Renders one method: volren's CLI, or the VTK peer when sets name one ("peer=fixed|gpu")."""
    peers = [s.split("=", 1)[1] for s in sets if s.startswith("peer=")]
    if not peers:
        return volren.render(scene_path, output, sets, repeat=repeat)
    if not volren.has_peer():
        raise RuntimeError("VTK peer: needs build/bin/volren_peer_vtk and an X display (./run bench accuracy has both)")
    stats = volren.peer(scene_path, output, [s for s in sets if not s.startswith("peer=")], peers[0], repeat,
                        os.cpu_count() if peers[0] == "fixed" else None)
    return {"renderer": stats["mapper"], "seconds": stats["seconds"], "samples": ""}


def common_sets():
    return [f"image.width={SIZE}", f"image.height={SIZE}", "sampling.jitter=false"]


def reference_rate(scene):
    """Samples per voxel of the scene's reference and of every method's own limit."""
    return SCENES[scene].get("reference_rate", 16)


def reference(volren, scene, work, step_fraction):
    """Renders the scene's reference at 1/step_fraction of a voxel; returns (path, stats)."""
    spec = SCENES[scene]
    sets = common_sets() + ["renderer=cpu", "classification=post", "filter=catmull_rom", "sampling.early_termination=1"]
    if "analytic" in spec:
        sets += spec["analytic"] + [f"sampling.step={spec['analytic_scale'] / step_fraction}"]
    else:
        sets += [f"sampling.step={1.0 / step_fraction}"]
    path = os.path.join(work, f"{scene}_reference_{step_fraction}.exr")
    stats = volren.render(spec["path"], path, sets, repeat=1)
    return path, stats


# The settings a method's own limit leaves out, the sources of sampling error: the step (-> 0), jitter (off) and the
# framebuffer's precision (the float default). Everything else (renderer, classification, filter, gradient, table
# size) is the method and stays.
SAMPLING_SETTINGS = ("sampling.step=", "sampling.jitter=", "gl.framebuffer=")


def limit_key(sets):
    """The overrides of a method's converged limit, less the step."""
    kept = [s for s in sets if not s.startswith(SAMPLING_SETTINGS)]
    if "renderer=gl2d" in kept and "gl.interpolate_slices=true" not in kept:
        kept.append("gl.interpolate_slices=true")  # gl2d's step goes below a voxel only between interpolated slices
    return tuple(kept)


def is_slicer(key):
    return "renderer=gl2d" in key or "renderer=gl3d" in key


def cpu_counterpart(key):
    """The CPU raycaster's limit of the same method: a slicer's limit is the same integral, sliced."""
    return tuple("renderer=cpu" if s.startswith("renderer=") else s for s in key if s != "gl.interpolate_slices=true")


class Limits:
    """Every method's own converged limit on one scene, each rendered once (methods differing only in step, jitter
    or framebuffer share one), with its convergence: the same limit at twice the rate, except for the slicers."""

    def __init__(self, volren, scene, work):
        self.volren, self.scene, self.work = volren, scene, work
        self.entries = {}

    def get(self, key):
        if key not in self.entries:
            self.entries[key] = self.render(key)
        return self.entries[key]

    def render(self, key):
        rate = reference_rate(self.scene)
        path = os.path.join(self.work, f"{self.scene}_limit_{len(self.entries)}.exr")
        def sets(step_fraction):
            return common_sets() + list(key) + [f"sampling.step={1.0 / step_fraction}", "sampling.early_termination=1"]
        entry = {"key": key, "families": [], "image": None, "error": None, "convergence": None}
        try:
            stats = run_method(self.volren, SCENES[self.scene]["path"], path, sets(rate), 1)
            entry.update(image=benchlib.read_rgb(path), seconds=stats["seconds"], samples=stats["samples"])
            if not is_slicer(key):
                check = path.replace(".exr", "_check.exr")
                run_method(self.volren, SCENES[self.scene]["path"], check, sets(2 * rate), 1)
                entry["convergence"] = benchlib.compare(benchlib.read_rgb(check), entry["image"])
        except RuntimeError as error:
            entry["error"] = str(error).split(": ", 1)[-1]
        print(f"  limit {' '.join(key)}: " + (f"{entry['seconds']:.1f} s" if entry["image"] is not None
                                               else f"not rendered ({entry['error']})"), flush=True)
        return entry


def pareto_front(rows, metric="rmse"):
    """The rows no other row beats in both time and the metric, by increasing time."""
    front = []
    for row in sorted((r for r in rows if r.get(metric) is not None), key=lambda r: (r["seconds"], r[metric])):
        if not front or row[metric] < front[-1][metric]:
            front.append(row)
    return front


def is_gl_family(family):
    """The families of the GL renderers' chart (docs/gl-backend.md), with the CPU baseline beside them."""
    return family.startswith(("gl2d", "gl3d", "glray", "vtkGPU")) or family == "cpu post trilinear"


# A measurement from before pre-integration was reworked (exact opacity from the antiderivative of the extinction,
# colour from four parts of the segment: docs/pipelines.md), read from the CSV as committed then, to draw beside
# today's: scene -> (revision holding the CSV, commit it was measured on).
BEFORE = {"ramp_high_frequency": ("d00e29c", "46d8925e8f")}


def before_rows(scene):
    """The pre-integrated rows of the scene's CSV before the rework, or [] where there is none."""
    if scene not in BEFORE:
        return []
    revision, measured = BEFORE[scene]
    text = subprocess.run(["git", "-C", benchlib.ROOT, "show", f"{revision}:docs/accuracy_{scene}.csv"],
                          capture_output=True, text=True).stdout
    rows = []
    for row in csv.DictReader(io.StringIO(text)):
        if row["family"].startswith("cpu preintegrated"):
            rows.append({"family": f"{row['family']}, before ({measured})", "label": row["label"],
                         "seconds": float(row["seconds"]), "rmse": float(row["rmse"]),
                         "max_error": float(row["max_error"])})
    return rows


FLOOR = 1e-5  # errors below this (a method at its own limit) are drawn on the chart's floor


def chart(scene, rows, reference_rmse, path, title=None, before=()):
    figure, axes = plt.subplots(1, 2, figsize=(15, 5.6), sharey=True)
    families = list(dict.fromkeys(r["family"] for r in rows))
    colours = plt.cm.tab20.colors
    for index, family in enumerate(families):
        points = [r for r in rows if r["family"] == family]
        colour = colours[index % len(colours)]
        marker = "os^Dv<>ph*"[index % 10]
        for axis, metric in zip(axes, ("rmse", "sampling_rmse")):
            shown = [r for r in points if r.get(metric) is not None]
            axis.plot([r["seconds"] for r in shown], [max(r[metric], FLOOR) for r in shown], marker=marker,
                      color=colour, label=family if axis is axes[0] else None, linewidth=1, markersize=5)
            for r in shown:
                axis.annotate(r["label"], (r["seconds"], max(r[metric], FLOOR)), fontsize=6, xytext=(3, 2),
                              textcoords="offset points", color=colour)
    for index, family in enumerate(dict.fromkeys(r["family"] for r in before)):
        points = [r for r in before if r["family"] == family]
        axes[0].plot([r["seconds"] for r in points], [r["rmse"] for r in points], marker="os"[index % 2],
                     fillstyle="none", color="grey", linestyle="--", linewidth=1, markersize=6, label=family)
    for axis, metric, name in zip(axes, ("rmse", "sampling_rmse"), ("Pareto front", "Pareto front (own limit)")):
        front = pareto_front(rows, metric)
        axis.step([r["seconds"] for r in front], [max(r[metric], FLOOR) for r in front], where="post", color="black",
                  linestyle="--", linewidth=1.2, label=name)
    axes[0].axhline(reference_rmse, color="grey", linestyle=":", linewidth=1,
                    label=f"reference convergence ({reference_rmse:.1e})")
    truth = "analytic" in SCENES[scene]
    names = ("RMSE against the ground truth (analytic signal)" if truth else
             "RMSE against the scene reference (Catmull-Rom's limit)",
             f"RMSE against the method's own limit (sampling error; below {FLOOR:.0e} drawn at {FLOOR:.0e})")
    for axis, name in zip(axes, names):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("median frame time, seconds (2 threads; GL renderers on Mesa llvmpipe)")
        axis.set_title(name, fontsize=10)
        axis.grid(True, which="both", alpha=0.25)
        axis.yaxis.set_tick_params(labelleft=True)
    axes[0].set_ylabel("RMSE over RGB")
    figure.suptitle(title or f"{scene}: error against time ({SIZE}x{SIZE}; labels: step in voxels, or the setting)")
    handles, labels = [], []
    for axis in axes:
        h, l = axis.get_legend_handles_labels()
        handles += h
        labels += l
    figure.legend(handles, labels, fontsize=7, loc="center right")
    figure.tight_layout(rect=(0, 0, 0.80, 1))
    figure.savefig(path, dpi=110)
    plt.close(figure)


def budget_reading(rows, metric):
    front = pareto_front(rows, metric)
    lines = []
    for budget in (0.05, 0.03, 0.02, 0.01, 0.005, 0.0025, 0.001):
        meeting = [r for r in front if r[metric] <= budget]
        if meeting:
            best = meeting[0]
            own = "not rendered" if best["sampling_rmse"] is None else f"{best['sampling_rmse']:.4f}"
            lines.append(f"- RMSE <= {budget}: **{best['family']} {best['label']}** ({best['seconds'] * 1000:.1f} ms; "
                         f"RMSE {best['rmse']:.4f} against the reference, {own} against its own limit)")
        else:
            lines.append(f"- RMSE <= {budget}: no measured method reaches it")
    return "\n".join(lines)


def step_needed(rows):
    """For each family with a limit, its cheapest measured setting within each budget of its own limit."""
    budgets = (0.01, 0.005, 0.0025, 0.001)
    lines = []
    for family in dict.fromkeys(r["family"] for r in rows if r["sampling_rmse"] is not None):
        points = sorted((r for r in rows if r["family"] == family), key=lambda r: r["seconds"])
        line = {"family": family}
        for budget in budgets:
            meeting = [r for r in points if r["sampling_rmse"] <= budget]
            line[budget] = f"{meeting[0]['label']} ({meeting[0]['seconds'] * 1000:.0f} ms)" if meeting else "-"
        lines.append(line)
    return benchlib.markdown_table(lines, ["family", *budgets],
                                   ["method", *(f"within {budget} of its limit" for budget in budgets)])


def limits_table(scene, limits, reference_image):
    """One row per distinct limit: its cost, its convergence and its distance from the scene's reference."""
    rows = []
    for key, entry in limits.entries.items():
        row = {"families": ", ".join(entry["families"]) or "(" + " ".join(key) + ")"}
        if entry["image"] is None:
            row["note"] = f"not rendered: {entry['error']}"
            rows.append(row)
            continue
        against = benchlib.compare(entry["image"], reference_image)
        row.update(seconds=entry["seconds"], rmse=against["rmse"], max_error=against["max_error"])
        if entry["convergence"] is not None:
            row["convergence"] = f"{entry['convergence']['rmse']:.1e}"
        elif is_slicer(key):
            counterpart = limits.entries.get(cpu_counterpart(key))
            if counterpart is not None and counterpart["image"] is not None:
                distance = benchlib.compare(entry["image"], counterpart["image"])["rmse"]
                row["note"] = f"not checked at 2x; {distance:.1e} from the CPU's limit"
        rows.append(row)
    truth = "ground truth" if "analytic" in SCENES[scene] else "reference"
    return benchlib.markdown_table(rows, ["families", "seconds", "convergence", "rmse", "max_error", "note"],
                                   ["limit of", "seconds", "converged (RMSE vs 2x rate)", f"RMSE vs {truth}",
                                    f"max vs {truth}", "note"],
                                   {"seconds": ".2f", "rmse": ".5f", "max_error": ".4f"})


def before_after(rows, before):
    """Pre-integration before and after its rework, step by step, against the same reference."""
    now = {(r["family"], r["label"]): r for r in rows}
    lines = []
    for old in before:
        family = old["family"].split(", before")[0]
        new = now.get((family, old["label"]))
        if new is not None:
            lines.append({"family": family, "label": old["label"], "before_rmse": old["rmse"],
                          "before_max": old["max_error"], "rmse": new["rmse"], "max_error": new["max_error"],
                          "sampling_rmse": new["sampling_rmse"]})
    return benchlib.markdown_table(lines, ["family", "label", "before_rmse", "before_max", "rmse", "max_error",
                                           "sampling_rmse"],
                                   ["method", "step", "RMSE before", "max before", "RMSE now", "max now",
                                    "RMSE vs own limit now"],
                                   {"before_rmse": ".5f", "before_max": ".4f", "rmse": ".5f", "max_error": ".4f",
                                    "sampling_rmse": ".5f"})


def main():
    arguments = benchlib.parse_arguments(__doc__, lambda parser: parser.add_argument("--scenes", default=",".join(SCENES)))
    volren = benchlib.Volren(arguments.build_dir)
    page = os.path.join(arguments.docs_dir, "accuracy.md")
    columns = ["scene", "family", "label", "renderer", "seconds", "samples", "rmse", "max_error", "ssim",
               "one_minus_ssim", "pareto", "sampling_rmse", "sampling_max_error", "sampling_pareto", "limit"]
    with tempfile.TemporaryDirectory() as work:
        for scene in arguments.scenes.split(","):
            spec = SCENES[scene]
            print(f"[{scene}] reference ...", flush=True)
            rate = reference_rate(scene)
            reference_path, reference_stats = reference(volren, scene, work, rate)
            check_path, _ = reference(volren, scene, work, 2 * rate)
            reference_image = benchlib.read_rgb(reference_path)
            convergence = benchlib.compare(benchlib.read_rgb(check_path), reference_image)
            limits = Limits(volren, scene, work)
            rows, skipped = [], []
            for family, label, sets in methods(scene):
                output = os.path.join(work, "method.exr")
                try:
                    stats = run_method(volren, spec["path"], output,
                                       common_sets() + [f"sampling.early_termination={EARLY_TERMINATION}"] + sets,
                                       arguments.repeat)
                except RuntimeError as error:
                    # A renderer that rejects a setting says why; the page lists what was not measured.
                    skipped.append(f"{family} {label}: {str(error).split(': ', 1)[-1]}")
                    print(f"  skipped {family} {label}: {error}", flush=True)
                    continue
                image = benchlib.read_rgb(output)
                metrics = benchlib.compare(image, reference_image)
                # The VTK peers get no limit of their own: the fixed-point mapper's, at 1/16 voxel, was still
                # 2.6e-3 from itself at 1/32 on marschner_lobb_unshaded, too far from converged to measure against.
                limit = None if any(s.startswith("peer=") for s in sets) else limits.get(limit_key(sets))
                # Named by family, and by the setting where a family's setting is not the step (gradient=sobel).
                name = family if label.replace(".", "", 1).isdigit() else f"{family} {label}"
                if limit is not None and name not in limit["families"]:
                    limit["families"].append(name)
                own = benchlib.compare(image, limit["image"]) if limit and limit["image"] is not None else None
                row = {"scene": scene, "family": family, "label": label, "renderer": stats["renderer"],
                       "seconds": stats["seconds"], "samples": stats["samples"], **metrics,
                       "one_minus_ssim": 1.0 - metrics["ssim"],
                       "sampling_rmse": own["rmse"] if own else None,
                       "sampling_max_error": own["max_error"] if own else None,
                       "limit": " ".join(limit["key"]) if limit else ""}
                rows.append(row)
                print(f"  {family:28s} {label:8s} {row['seconds'] * 1000:8.1f} ms  rmse {row['rmse']:.5f}  "
                      f"max {row['max_error']:.4f}  ssim {row['ssim']:.4f}  own limit: "
                      + (f"rmse {own['rmse']:.5f} max {own['max_error']:.4f}" if own else "none"), flush=True)
            for metric, column in (("rmse", "pareto"), ("sampling_rmse", "sampling_pareto")):
                front = pareto_front(rows, metric)
                for row in rows:
                    row[column] = "yes" if row in front else ""
            benchlib.write_csv(os.path.join(arguments.docs_dir, f"accuracy_{scene}.csv"), rows, columns)
            before = before_rows(scene)
            chart(scene, rows, convergence["rmse"], os.path.join(arguments.docs_dir, "images", f"accuracy_{scene}.png"),
                  before=before)
            gl_rows = [r for r in rows if is_gl_family(r["family"])]
            chart(scene, gl_rows, convergence["rmse"],
                  os.path.join(arguments.docs_dir, "images", f"accuracy_gl_{scene}.png"),
                  f"{scene}: GL renderers (llvmpipe), error against time ({SIZE}x{SIZE})")
            truth = "analytic" in spec
            kind = "the analytic signal (float, 8x finer grid), Catmull-Rom" if truth else "post, Catmull-Rom"
            smallest = min(r["rmse"] for r in rows)
            summary = [f"Measured on {benchlib.machine()}; `./run bench accuracy --scenes {scene}`.", "",
                       f"Reference ({'ground truth' if truth else 'no ground truth: Catmull-Rom, not the truth'}): "
                       f"{kind}, step 1/{rate} voxel, no early termination, "
                       f"{reference_stats['samples']:,} samples in {reference_stats['seconds']:.1f} s. "
                       f"Against the same at 1/{2 * rate} voxel: RMSE {convergence['rmse']:.2e}, "
                       f"max {convergence['max_error']:.2e}, {smallest / convergence['rmse']:.1f}x below the "
                       f"smallest method error ({smallest:.2e}).", "",
                       f"![{scene}: error against time](images/accuracy_{scene}.png)", "",
                       "Cheapest measured method on the Pareto front for each error budget, against "
                       + ("the ground truth (sampling and reconstruction error together):" if truth else
                          "the reference (for any filter but Catmull-Rom, this counts its difference from "
                          "Catmull-Rom as error):"), "",
                       budget_reading(rows, "rmse"), "",
                       "... and against each method's own limit (sampling error alone; a method close to its "
                       "own limit can still be far from the reference: read it with the limits below):", "",
                       budget_reading(rows, "sampling_rmse"), "",
                       "The cheapest measured setting of each method within a budget of its own limit "
                       "(its sampling error; '-': no measured setting):", "", step_needed(rows), "",
                       f"Each method's own limit (step 1/{rate} voxel, no early termination, no jitter, float "
                       f"framebuffer) and its distance from the {'ground truth: the reconstruction error' if truth else 'reference: a difference between methods, not an error'}:",
                       "", limits_table(scene, limits, reference_image), ""]
            if before:
                summary += [f"Pre-integration before its rework (commit {BEFORE[scene][1]}, CSV as of "
                            f"{BEFORE[scene][0]}) and now, against the same reference:", "",
                            before_after(rows, before), ""]
            summary += ["<details><summary>All measurements (also in "
                        f"<code>accuracy_{scene}.csv</code>)</summary>", "",
                        benchlib.markdown_table(rows, ["family", "label", "seconds", "samples", "rmse", "max_error",
                                                       "ssim", "pareto", "sampling_rmse", "sampling_max_error",
                                                       "sampling_pareto"],
                                                ["method", "setting", "seconds", "samples", "RMSE vs ref",
                                                 "max vs ref", "SSIM vs ref", "Pareto", "RMSE vs own limit",
                                                 "max vs own limit", "Pareto (own limit)"],
                                                {"seconds": ".4f", "samples": ",", "rmse": ".5f",
                                                 "max_error": ".4f", "ssim": ".4f", "sampling_rmse": ".5f",
                                                 "sampling_max_error": ".4f"}), "", "</details>"]
            if skipped:
                summary += ["", "Not measured (the renderer rejects the setting):", ""]
                summary += [f"- {line}" for line in skipped]
            benchlib.replace_section(page, f"accuracy {scene}", "\n".join(summary))
            print(f"[{scene}] wrote accuracy_{scene}.csv, images/accuracy_{scene}.png, accuracy.md", flush=True)


if __name__ == "__main__":
    main()
