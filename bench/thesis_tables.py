#!/usr/bin/python3
"""The thesis's tables 8.1-8.5 (Jonsson 2005), redone with volren on engine_like and on the MNI head.

Usage: bench/thesis_tables.py BUILD_DIR DOCS_DIR [--repeat 3]   (./run bench thesis)

The thesis rendered the 256x256x109 CT engine on an Athlon XP 2000+ (raycasting, one thread) and a GeForce 3
(slicing). Its axes: render mode (Pre BW = pre_grey, Pre = pre, Post = post; 2D and 3D slicing with a 1D TF, 3D
with the 2D surfaces and isovalue TFs) x transfer function (region-boundary "surfaces", isovalue contours) x
transparency (high; more opaque) x screen (500^2, 648^2) x early ray termination x shading. volren adds
pre-integrated classification (1D TF) and its own renderers. "Transparent" and "opaque" are the same transfer
function with opacity_unit_distance 4 and 0.25 world units (an alpha reached over 4 voxels, or over a quarter).

Every configuration is rendered with --repeat (median frame time; set-up excluded) on all cores; GL renderers
run on Mesa llvmpipe, which is the CPU, not a GPU. Writes DOCS_DIR/thesis_tables.csv and the tables in
DOCS_DIR/results.md between its markers.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402

DATASETS = {
    "engine_like": {"surfaces": os.path.join(benchlib.SCENES, "engine_region_boundaries.json"),
                    "isovalue": os.path.join(benchlib.SCENES, "engine_isovalue_contours.json"),
                    "1d": os.path.join(benchlib.SCENES, "engine_like.json")},
    "mni_head": {"surfaces": os.path.join(benchlib.BENCH_SCENES, "mni_region_boundaries.json"),
                 "isovalue": os.path.join(benchlib.BENCH_SCENES, "mni_isovalue_contours.json"),
                 "1d": os.path.join(benchlib.SCENES, "default.json")},
}
OPACITY_UNIT_DISTANCE = {"transparent": 4.0, "opaque": 0.25}
MODE_NAMES = {"pre_grey": "Pre BW", "pre": "Pre", "post": "Post", "preintegrated": "Pre-integrated"}

# The thesis's figures (tables 8.1-8.5), keyed like volren's rows: (table, mode, tf, size) -> (samples, seconds)
# or (table, mode, tf) -> fps.
THESIS_CPU = {
    ("8.1", "pre_grey", "surfaces", 500): (96820855, 104.6), ("8.1", "pre_grey", "isovalue", 500): (110187646, 115.7),
    ("8.1", "pre_grey", "surfaces", 648): (162772369, 173.0), ("8.1", "pre", "surfaces", 500): (96820855, 129.8),
    ("8.1", "pre", "isovalue", 500): (110187646, 144.1), ("8.1", "pre", "surfaces", 648): (162772369, 223.3),
    ("8.1", "post", "surfaces", 500): (95169921, 158.6), ("8.1", "post", "isovalue", 500): (110054277, 179.6),
    ("8.1", "post", "surfaces", 648): (160021312, 259.2),
    ("8.2", "pre_grey", "surfaces", 500): (51537627, 59.9), ("8.2", "pre_grey", "isovalue", 500): (54749036, 63.5),
    ("8.2", "pre", "surfaces", 500): (51537627, 74.6), ("8.2", "pre", "isovalue", 500): (54749036, 76.5),
    ("8.2", "post", "surfaces", 500): (51778596, 86.9), ("8.2", "post", "isovalue", 500): (54501375, 92.7),
    ("8.3", "pre_grey", "surfaces", 500): (112068386, 119.3), ("8.3", "pre_grey", "isovalue", 500): (112068386, 116.7),
    ("8.3", "pre", "surfaces", 500): (112068386, 149.9), ("8.3", "pre", "isovalue", 500): (112068386, 145.5),
    ("8.3", "post", "surfaces", 500): (112068386, 186.1), ("8.3", "post", "isovalue", 500): (112068386, 181.5),
}
THESIS_GL = {  # (shaded, renderer, tf) -> fps at 500x500
    (False, "gl2d", "1d"): 11.0, (False, "gl3d", "1d"): 4.5, (False, "gl3d", "surfaces"): 4.5,
    (False, "gl3d", "isovalue"): 4.5,
    (True, "gl2d", "1d"): 10.7, (True, "gl3d", "1d"): 3.5, (True, "gl3d", "surfaces"): 0.7,
    (True, "gl3d", "isovalue"): 0.7,
}
TABLES = {  # the thesis's table -> (transparency, early termination, shaded)
    "8.1": ("transparent", True, True), "8.2": ("opaque", True, True), "8.3": ("transparent", False, True),
}


def cpu_configurations():
    for mode, tf in [(m, t) for m in ("pre_grey", "pre", "post") for t in ("surfaces", "isovalue")] + \
                    [("post", "1d"), ("preintegrated", "1d")]:
        for transparency in ("transparent", "opaque"):
            for early in (True, False):
                for shaded in (True, False):
                    sizes = (500, 648) if (transparency == "transparent" and early) else (500,)
                    for size in sizes:
                        yield {"renderer": "cpu", "mode": mode, "tf": tf, "transparency": transparency,
                               "early_termination": early, "shaded": shaded, "size": size}


def gl_configurations():
    for shaded in (False, True):
        for renderer, mode, tf in [("gl2d", "post", "1d"), ("gl3d", "post", "1d"), ("gl3d", "post", "surfaces"),
                                   ("gl3d", "post", "isovalue"), ("gl3d", "preintegrated", "1d"),
                                   ("glray", "post", "1d"), ("glray", "post", "surfaces"),
                                   ("glray", "post", "isovalue")]:
            yield {"renderer": renderer, "mode": mode, "tf": tf, "transparency": "transparent",
                   "early_termination": True, "shaded": shaded, "size": 500}


def overrides(configuration):
    sets = [f"renderer={configuration['renderer']}", f"classification={configuration['mode']}",
            f"image.width={configuration['size']}", f"image.height={configuration['size']}",
            f"transfer_function.opacity_unit_distance={OPACITY_UNIT_DISTANCE[configuration['transparency']]}",
            f"sampling.early_termination={0.99 if configuration['early_termination'] else 1}",
            "sampling.step=0.5", "sampling.jitter=false", "filter=trilinear"]
    if not configuration["shaded"]:
        sets.append("shading=none")
    return sets


def main():
    arguments = benchlib.parse_arguments(__doc__, lambda parser: parser.add_argument("--datasets", default=",".join(DATASETS)))
    volren = benchlib.Volren(arguments.build_dir)
    rows, skipped = [], []
    with tempfile.TemporaryDirectory() as work:
        for dataset in arguments.datasets.split(","):
            scenes = DATASETS[dataset]
            for configuration in list(cpu_configurations()) + list(gl_configurations()):
                output = os.path.join(work, "frame.png")
                try:
                    stats = volren.render(scenes[configuration["tf"]], output, overrides(configuration),
                                          repeat=arguments.repeat)
                except RuntimeError as error:
                    skipped.append(f"{dataset} {configuration['renderer']} {configuration['mode']} "
                                   f"{configuration['tf']}: {str(error).split(': ', 1)[-1]}")
                    print("  skipped", skipped[-1], flush=True)
                    continue
                row = {"dataset": dataset, **configuration, "samples": stats["samples"],
                       "samples_skipped": stats["samples_skipped"], "seconds": stats["seconds"],
                       "fps": 1.0 / stats["seconds"], "samples_per_second": stats["samples"] / stats["seconds"],
                       "lattice_samples": stats["samples"] + stats["samples_skipped"],
                       "slices": stats.get("gl", {}).get("slices", ""),
                       "setup_seconds": stats["setup_seconds"], "threads": stats["threads"]}
                rows.append(row)
                print(f"  {dataset:12s} {row['renderer']:6s} {row['mode']:14s} {row['tf']:9s} {row['transparency']:12s}"
                      f" et={int(row['early_termination'])} shaded={int(row['shaded'])} {row['size']}  "
                      f"{row['samples']:>11,} samples {row['seconds']:.3f} s", flush=True)
    columns = ["dataset", "renderer", "mode", "tf", "transparency", "early_termination", "shaded", "size", "samples",
               "samples_skipped", "lattice_samples", "slices", "seconds", "fps", "samples_per_second", "setup_seconds", "threads"]
    benchlib.write_csv(os.path.join(arguments.docs_dir, "thesis_tables.csv"), rows, columns)

    def find(**keys):
        for row in rows:
            if all(row.get(k) == v for k, v in keys.items()):
                return row
        return None

    sections = [f"Measured on {benchlib.machine()}; `./run bench thesis` (every configuration, also those not "
                "shown here, in `thesis_tables.csv`)."]
    for table, (transparency, early, shaded) in TABLES.items():
        for dataset in DATASETS:
            lines = []
            for (number, mode, tf, size), (thesis_samples, thesis_seconds) in THESIS_CPU.items():
                if number != table:
                    continue
                shown = find(dataset=dataset, renderer="cpu", mode=mode, tf=tf, transparency=transparency,
                             early_termination=early, shaded=shaded, size=size)
                unshaded = find(dataset=dataset, renderer="cpu", mode=mode, tf=tf, transparency=transparency,
                                early_termination=early, shaded=False, size=size)
                if not shown:
                    continue
                line = {"mode": MODE_NAMES[mode], "tf": {"surfaces": "Surfaces", "isovalue": "Isovalue"}[tf],
                        "screen": f"{size} * {size}", "samples": shown["samples"],
                        "lattice": shown["lattice_samples"], "seconds": shown["seconds"],
                        "rate": shown["samples_per_second"] / 1e6,
                        "unshaded": unshaded["seconds"] if unshaded else ""}
                if dataset == "engine_like":
                    line.update({"thesis_samples": thesis_samples, "thesis_seconds": thesis_seconds,
                                 "thesis_rate": thesis_samples / thesis_seconds / 1e6,
                                 "speedup": thesis_seconds / shown["seconds"]})
                lines.append(line)
            for mode, tf in (("post", "1d"), ("preintegrated", "1d")):
                for size in ((500, 648) if table == "8.1" else (500,)):
                    shown = find(dataset=dataset, renderer="cpu", mode=mode, tf=tf, transparency=transparency,
                                 early_termination=early, shaded=shaded, size=size)
                    unshaded = find(dataset=dataset, renderer="cpu", mode=mode, tf=tf, transparency=transparency,
                                    early_termination=early, shaded=False, size=size)
                    if shown:
                        lines.append({"mode": MODE_NAMES[mode], "tf": "1D", "screen": f"{size} * {size}",
                                      "samples": shown["samples"], "lattice": shown["lattice_samples"],
                                      "seconds": shown["seconds"],
                                      "rate": shown["samples_per_second"] / 1e6,
                                      "unshaded": unshaded["seconds"] if unshaded else ""})
            columns = ["mode", "tf", "screen", "samples", "lattice", "seconds", "unshaded", "rate"]
            headers = ["Render mode", "Transfer function", "Screen res", "Samples", "Lattice samples", "Seconds",
                       "Seconds unshaded", "M samples/s"]
            if dataset == "engine_like":
                columns += ["thesis_samples", "thesis_seconds", "thesis_rate", "speedup"]
                headers += ["Thesis samples", "Thesis seconds", "Thesis M samples/s", "Speed-up"]
            title = {"8.1": "high transparency, early ray termination on",
                     "8.2": "more opaque, early ray termination on",
                     "8.3": "high transparency, early ray termination off"}[table]
            sections += ["", f"### Table {table} ({title}): {dataset}", "",
                         benchlib.markdown_table(lines, columns, headers,
                                                 {"samples": ",", "lattice": ",", "seconds": ".3f", "unshaded": ".3f", "rate": ".1f",
                                                  "thesis_samples": ",", "thesis_seconds": ".1f",
                                                  "thesis_rate": ".2f", "speedup": ".0f"})]
    for shaded in (False, True):
        for dataset in DATASETS:
            lines = []
            for renderer, mode, tf in [("gl2d", "post", "1d"), ("gl3d", "post", "1d"), ("gl3d", "post", "surfaces"),
                                       ("gl3d", "post", "isovalue"), ("gl3d", "preintegrated", "1d"),
                                       ("glray", "post", "1d"), ("glray", "post", "surfaces"),
                                       ("glray", "post", "isovalue")]:
                shown = find(dataset=dataset, renderer=renderer, mode=mode, tf=tf, shaded=shaded)
                if not shown:
                    continue
                line = {"mode": f"{renderer} {MODE_NAMES[mode].lower()}",
                        "tf": {"1d": "1D TF", "surfaces": "2D surfaces", "isovalue": "2D isovalue"}[tf],
                        "screen": "500 * 500", "fps": shown["fps"], "slices": shown["slices"] or "",
                        "samples": shown["samples"] or ""}
                thesis_fps = THESIS_GL.get((shaded, renderer, tf)) if mode == "post" else None
                if dataset == "engine_like" and thesis_fps:
                    line["thesis_fps"] = thesis_fps
                lines.append(line)
            columns = ["mode", "tf", "screen", "fps", "slices", "samples"] + \
                (["thesis_fps"] if dataset == "engine_like" else [])
            headers = ["Render mode", "Transfer function", "Screen res", "FPS (llvmpipe)", "Slices", "Samples"] + \
                (["Thesis FPS (GeForce 3)"] if dataset == "engine_like" else [])
            number = "8.5" if shaded else "8.4"
            sections += ["", f"### Table {number} ({'shading on' if shaded else 'no shading'}): {dataset}", "",
                         benchlib.markdown_table(lines, columns, headers,
                                                 {"fps": ".2f", "thesis_fps": ".1f"})]
    if skipped:
        sections += ["", "Not measured (the renderer rejects the setting):", ""] + [f"- {s}" for s in skipped]
    benchlib.replace_section(os.path.join(arguments.docs_dir, "results.md"), "thesis tables", "\n".join(sections))
    print(f"wrote {arguments.docs_dir}/thesis_tables.csv and results.md")


if __name__ == "__main__":
    main()
