#!/usr/bin/python3
"""How cost grows: frame time and peak memory against image size, volume size and step, with fitted exponents,
and thread scaling on 1 and 2 cores.

Usage: bench/scaling.py BUILD_DIR DOCS_DIR [--repeat 3]   (./run bench scaling)

Each point is one process under /usr/bin/time (peak resident set size, the whole process: volume, gradients,
tables, image) rendering --repeat frames (median frame time). The exponent k is the least-squares slope of
log(time) over log(size): an image's cost should grow as pixels^1, a volume's (n^3 voxels, image fixed) as about
n^1 per ray, a step's as step^-1. Writes DOCS_DIR/scaling.csv, DOCS_DIR/images/scaling.png and the tables in
DOCS_DIR/scaling.md between its markers.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SCENES = benchlib.MAIN_SCENES
BASE = ["renderer=cpu", "classification=post", "filter=trilinear", "sampling.jitter=false"]


def main():
    arguments = benchlib.parse_arguments(__doc__)
    volren = benchlib.Volren(arguments.build_dir)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        output = os.path.join(work, "frame.png")

        def measure(series, scene, x, sets, threads=None, path=None):
            stats = volren.render_with_peak_memory(path or SCENES[scene], output, BASE + sets,
                                                   repeat=arguments.repeat, threads=threads)
            row = {"series": series, "scene": scene, "x": x, "seconds": stats["seconds"],
                   "setup_seconds": stats["setup_seconds"], "samples": stats["samples"],
                   "peak_bytes": stats["peak_bytes"], "threads": stats["threads"]}
            rows.append(row)
            print(f"  {series:8s} {scene:12s} x={x:<8} {row['seconds']:.4f} s  set-up {row['setup_seconds']:.3f} s  "
                  f"peak {row['peak_bytes'] / 2**20:.0f} MiB", flush=True)

        for scene in SCENES:
            for size in (256, 512, 1024, 2048):
                measure("image", scene, size, [f"image.width={size}", f"image.height={size}", "sampling.step=0.5"])
            for step in (2, 1, 0.5, 0.25, 0.125):
                measure("step", scene, step, ["image.width=512", "image.height=512", f"sampling.step={step}"])
            for threads in (1, 2):
                measure("threads", scene, threads, ["image.width=512", "image.height=512", "sampling.step=0.5"],
                        threads=threads)
        for n in (64, 128, 256, 512):
            measure("volume", "engine_like", n, ["image.width=512", "image.height=512", "sampling.step=0.5",
                                                 f"volume.dims=[{n},{n},{n}]"])
    benchlib.write_csv(os.path.join(arguments.docs_dir, "scaling.csv"), rows,
                       ["series", "scene", "x", "seconds", "setup_seconds", "samples", "peak_bytes", "threads"])

    figure, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    fits = []
    for axis, series, xlabel, xfunction in (
            (axes[0], "image", "pixels", lambda x: x * x), (axes[1], "volume", "voxels (n^3, engine_like)",
                                                            lambda x: x ** 3),
            (axes[2], "step", "step (voxels)", lambda x: x)):
        twin = axis.twinx()
        for index, scene in enumerate(SCENES):
            points = [r for r in rows if r["series"] == series and r["scene"] == scene]
            if not points:
                continue
            xs = [xfunction(r["x"]) for r in points]
            time_exponent = benchlib.fit_exponent(xs, [r["seconds"] for r in points])
            memory_exponent = benchlib.fit_exponent(xs, [r["peak_bytes"] for r in points])
            samples_exponent = benchlib.fit_exponent(xs, [r["samples"] for r in points])
            fits.append({"series": series, "scene": scene, "over": xlabel, "time_exponent": time_exponent,
                         "samples_exponent": samples_exponent, "memory_exponent": memory_exponent,
                         "range": f"{points[0]['x']} .. {points[-1]['x']}"})
            colour = f"C{index}"
            axis.plot(xs, [r["seconds"] for r in points], marker="o", color=colour,
                      label=f"{scene} time (k={time_exponent:.2f})")
            twin.plot(xs, [r["peak_bytes"] / 2 ** 20 for r in points], marker="s", linestyle="--", color=colour,
                      alpha=0.6, label=f"{scene} peak memory (k={memory_exponent:.2f})")
        twin.set_yscale("log")
        twin.set_ylabel("peak memory, MiB (dashed)")
        twin.legend(fontsize=7, loc="lower right")
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel(xlabel)
        axis.set_ylabel("median frame time, s")
        axis.grid(True, which="both", alpha=0.25)
        axis.legend(fontsize=7, loc="upper left")
        axis.set_title(f"cost against {series}")
    figure.tight_layout()
    os.makedirs(os.path.join(arguments.docs_dir, "images"), exist_ok=True)
    figure.savefig(os.path.join(arguments.docs_dir, "images", "scaling.png"), dpi=110)
    plt.close(figure)

    threads = []
    for scene in SCENES:
        one = next(r for r in rows if r["series"] == "threads" and r["scene"] == scene and r["x"] == 1)
        two = next(r for r in rows if r["series"] == "threads" and r["scene"] == scene and r["x"] == 2)
        threads.append({"scene": scene, "one": one["seconds"], "two": two["seconds"],
                        "speedup": one["seconds"] / two["seconds"]})
    series_rows = [dict(r, peak_mib=r["peak_bytes"] / 2 ** 20) for r in rows if r["series"] != "threads"]
    sections = [f"Measured on {benchlib.machine()}; `./run bench scaling` (all points in `scaling.csv`).", "",
                "![cost against image size, volume size and step](images/scaling.png)", "",
                "Fitted exponents (time ~ x^k over the range measured):", "",
                benchlib.markdown_table(fits, ["series", "scene", "over", "range", "time_exponent",
                                               "samples_exponent", "memory_exponent"],
                                        ["series", "scene", "x", "range", "k (time)", "k (samples)",
                                         "k (peak memory)"],
                                        {"time_exponent": ".2f", "samples_exponent": ".2f", "memory_exponent": ".2f"}),
                "", "Thread scaling (512x512, step 0.5):", "",
                benchlib.markdown_table(threads, ["scene", "one", "two", "speedup"],
                                        ["scene", "1 thread (s)", "2 threads (s)", "speed-up"],
                                        {"one": ".4f", "two": ".4f", "speedup": ".2f"}),
                "", "<details><summary>Every point</summary>", "",
                benchlib.markdown_table(series_rows, ["series", "scene", "x", "seconds", "setup_seconds", "samples",
                                                      "peak_mib"],
                                        ["series", "scene", "x", "frame (s)", "set-up (s)", "samples",
                                         "peak MiB"],
                                        {"seconds": ".4f", "setup_seconds": ".3f", "samples": ",",
                                         "peak_mib": ".0f"}), "", "</details>"]
    benchlib.replace_section(os.path.join(arguments.docs_dir, "scaling.md"), "scaling", "\n".join(sections))
    print(f"wrote {arguments.docs_dir}/scaling.csv, images/scaling.png and scaling.md")


if __name__ == "__main__":
    main()
