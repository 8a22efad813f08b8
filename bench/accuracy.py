#!/usr/bin/python3
"""What accuracy costs in time: every method's frame time against its error from a converged reference.

Usage: bench/accuracy.py BUILD_DIR DOCS_DIR [--scenes a,b] [--quick]   (./run bench accuracy)

For each scene, a reference is rendered once: the analytic signal where one exists (marschner_lobb: the same
function generated in float on an 8x finer grid), otherwise the scene post-classified with the interpolating
Catmull-Rom cubic at a step of 1/16 voxel, early termination off. Convergence is shown by rendering the
reference again at half that step: the RMSE between the two is printed beside the chart and must be far below
every method's error. Then each method (renderer, classification, filter, gradient operator, step, jitter, GL
framebuffer precision and slice count) is rendered with --repeat 3 (median frame time, set-up excluded) and
compared with the reference: RMSE, maximum absolute error and SSIM over the RGB image.

Writes DOCS_DIR/accuracy_SCENE.csv, DOCS_DIR/images/accuracy_SCENE.png (log-log error against time, each
method family a curve, the Pareto front drawn) and the tables in DOCS_DIR/accuracy.md between its markers.
"""
import os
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


def reference(volren, scene, work, step_fraction):
    """Renders the converged reference at 1/step_fraction of a voxel; returns (path, stats)."""
    spec = SCENES[scene]
    sets = common_sets() + ["renderer=cpu", "classification=post", "filter=catmull_rom", "sampling.early_termination=1"]
    if "analytic" in spec:
        sets += spec["analytic"] + [f"sampling.step={spec['analytic_scale'] / step_fraction}"]
    else:
        sets += [f"sampling.step={1.0 / step_fraction}"]
    path = os.path.join(work, f"{scene}_reference_{step_fraction}.exr")
    stats = volren.render(spec["path"], path, sets, repeat=1)
    return path, stats


def pareto_front(rows):
    """The rows no other row beats in both time and RMSE, by increasing time."""
    front = []
    for row in sorted(rows, key=lambda r: (r["seconds"], r["rmse"])):
        if not front or row["rmse"] < front[-1]["rmse"]:
            front.append(row)
    return front


def is_gl_family(family):
    """The families of the GL renderers' chart (docs/gl-backend.md), with the CPU baseline beside them."""
    return family.startswith(("gl2d", "gl3d", "glray", "vtkGPU")) or family == "cpu post trilinear"


def chart(scene, rows, front, reference_rmse, path, title=None):
    figure, axes = plt.subplots(1, 2, figsize=(15, 5.2))
    families = sorted({r["family"] for r in rows}, key=lambda f: [r["family"] for r in rows].index(f))
    colours = plt.cm.tab20.colors
    for index, family in enumerate(families):
        points = [r for r in rows if r["family"] == family]
        colour = colours[index % len(colours)]
        marker = "os^Dv<>ph*"[index % 10]
        for axis, metric in zip(axes, ("rmse", "one_minus_ssim")):
            axis.plot([r["seconds"] for r in points], [max(r[metric], 1e-6) for r in points], marker=marker,
                      color=colour, label=family, linewidth=1, markersize=5)
            for r in points:
                axis.annotate(r["label"], (r["seconds"], max(r[metric], 1e-6)), fontsize=6, xytext=(3, 2),
                              textcoords="offset points", color=colour)
    axes[0].step([r["seconds"] for r in front], [r["rmse"] for r in front], where="post", color="black",
                 linestyle="--", linewidth=1.2, label="Pareto front (RMSE)")
    axes[0].axhline(reference_rmse, color="grey", linestyle=":", linewidth=1,
                    label=f"reference convergence ({reference_rmse:.1e})")
    for axis, name in zip(axes, ("RMSE against the converged reference", "1 - SSIM against the reference")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("median frame time, seconds (2 threads; GL renderers on Mesa llvmpipe)")
        axis.set_ylabel(name)
        axis.grid(True, which="both", alpha=0.25)
    axes[0].set_title(title or f"{scene}: error against time ({SIZE}x{SIZE})")
    axes[1].set_title("structural error (labels: step in voxels, or the setting)")
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, fontsize=7, loc="center right")
    figure.tight_layout(rect=(0, 0, 0.83, 1))
    figure.savefig(path, dpi=110)
    plt.close(figure)


def budget_reading(rows, front):
    lines = []
    for budget in (0.02, 0.01, 0.005, 0.0025, 0.001):
        meeting = [r for r in front if r["rmse"] <= budget]
        if meeting:
            best = meeting[0]
            lines.append(f"- RMSE <= {budget}: **{best['family']} {best['label']}** "
                         f"({best['seconds'] * 1000:.1f} ms, RMSE {best['rmse']:.4f}, SSIM {best['ssim']:.4f})")
        else:
            lines.append(f"- RMSE <= {budget}: no measured method reaches it")
    return "\n".join(lines)


def main():
    arguments = benchlib.parse_arguments(__doc__, lambda parser: parser.add_argument("--scenes", default=",".join(SCENES)))
    volren = benchlib.Volren(arguments.build_dir)
    page = os.path.join(arguments.docs_dir, "accuracy.md")
    columns = ["scene", "family", "label", "renderer", "seconds", "samples", "rmse", "max_error", "ssim",
               "one_minus_ssim", "pareto"]
    with tempfile.TemporaryDirectory() as work:
        for scene in arguments.scenes.split(","):
            spec = SCENES[scene]
            print(f"[{scene}] reference ...", flush=True)
            rate = spec.get("reference_rate", 16)
            reference_path, reference_stats = reference(volren, scene, work, rate)
            check_path, _ = reference(volren, scene, work, 2 * rate)
            reference_image = benchlib.read_rgb(reference_path)
            convergence = benchlib.compare(benchlib.read_rgb(check_path), reference_image)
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
                metrics = benchlib.compare(benchlib.read_rgb(output), reference_image)
                row = {"scene": scene, "family": family, "label": label, "renderer": stats["renderer"],
                       "seconds": stats["seconds"], "samples": stats["samples"], **metrics,
                       "one_minus_ssim": 1.0 - metrics["ssim"]}
                rows.append(row)
                print(f"  {family:28s} {label:8s} {row['seconds'] * 1000:8.1f} ms  rmse {row['rmse']:.5f}  "
                      f"max {row['max_error']:.4f}  ssim {row['ssim']:.4f}", flush=True)
            front = pareto_front(rows)
            for row in rows:
                row["pareto"] = "yes" if row in front else ""
            benchlib.write_csv(os.path.join(arguments.docs_dir, f"accuracy_{scene}.csv"), rows, columns)
            chart(scene, rows, front, convergence["rmse"],
                  os.path.join(arguments.docs_dir, "images", f"accuracy_{scene}.png"))
            gl_rows = [r for r in rows if is_gl_family(r["family"])]
            chart(scene, gl_rows, pareto_front(gl_rows), convergence["rmse"],
                  os.path.join(arguments.docs_dir, "images", f"accuracy_gl_{scene}.png"),
                  f"{scene}: GL renderers (llvmpipe), error against time ({SIZE}x{SIZE})")
            kind = "analytic signal (float, 8x finer grid)" if "analytic" in spec else "post, Catmull-Rom"
            smallest = min(r["rmse"] for r in rows)
            summary = [f"Measured on {benchlib.machine()}; `./run bench accuracy`.", "",
                       f"Reference: {kind}, step 1/{rate} voxel, no early termination, "
                       f"{reference_stats['samples']:,} samples in {reference_stats['seconds']:.1f} s. "
                       f"Against the same at 1/{2 * rate} voxel: RMSE {convergence['rmse']:.2e}, "
                       f"max {convergence['max_error']:.2e}, {smallest / convergence['rmse']:.1f}x below the "
                       f"smallest method error ({smallest:.2e}).", "",
                       f"![{scene}: error against time](images/accuracy_{scene}.png)", "",
                       "Cheapest measured method on the Pareto front for each error budget:", "",
                       budget_reading(rows, front), "",
                       "<details><summary>All measurements (also in "
                       f"<code>accuracy_{scene}.csv</code>)</summary>", "",
                       benchlib.markdown_table(rows, ["family", "label", "seconds", "samples", "rmse", "max_error",
                                                      "ssim", "pareto"],
                                               ["method", "setting", "seconds", "samples", "RMSE", "max", "SSIM",
                                                "Pareto"],
                                               {"seconds": ".4f", "samples": ",", "rmse": ".5f",
                                                "max_error": ".4f", "ssim": ".4f"}), "", "</details>"]
            if skipped:
                summary += ["", "Not measured (the renderer rejects the setting):", ""]
                summary += [f"- {line}" for line in skipped]
            benchlib.replace_section(page, f"accuracy {scene}", "\n".join(summary))
            print(f"[{scene}] wrote accuracy_{scene}.csv, images/accuracy_{scene}.png, accuracy.md", flush=True)


if __name__ == "__main__":
    main()
