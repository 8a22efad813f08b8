#!/usr/bin/python3
"""What each stage and effect costs, on engine_like and on the MNI head (512x512, step 0.5, 2 threads).

Usage: bench/costs.py BUILD_DIR DOCS_DIR [--repeat 3]   (./run bench costs)

One-time stages are read from --stats' set-up split (gradients, tables, pre-classification, macrocells), per-frame
effects from the median frame time of --repeat frames with the effect on and off (everything else equal), and
the savings of early termination and empty-space skipping as samples and time with and without. Writes
DOCS_DIR/costs.csv and the tables in DOCS_DIR/costs.md between its markers.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402

SCENES = benchlib.MAIN_SCENES
BASE = ["image.width=512", "image.height=512", "sampling.step=0.5", "sampling.jitter=false", "filter=trilinear",
        "renderer=cpu"]


def main():
    arguments = benchlib.parse_arguments(__doc__)
    volren = benchlib.Volren(arguments.build_dir)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        output = os.path.join(work, "frame.png")

        def measure(scene, stage, setting, sets):
            stats = volren.render(SCENES[scene], output, BASE + sets, repeat=arguments.repeat)
            row = {"scene": scene, "stage": stage, "setting": setting, "seconds": stats["seconds"],
                   "setup_seconds": stats["setup_seconds"], "samples": stats["samples"],
                   "samples_skipped": stats["samples_skipped"], "classify_seconds": stats["classify_seconds"],
                   **{k: v for k, v in stats["setup"].items()}}
            for stage_stats in stats.get("stages", []):  # the render plan's measured stages (docs/effects.md)
                row[f"{stage_stats['name']}_seconds"] = stage_stats["seconds"]
                row[f"{stage_stats['name']}_bytes"] = stage_stats["bytes"]
            rows.append(row)
            print(f"  {scene:12s} {stage:34s} {setting:28s} frame {row['seconds']:.4f} s  set-up "
                  f"{row['setup_seconds']:.4f} s  samples {row['samples']:,}", flush=True)
            return row

        for scene in SCENES:
            for gradient in ("central", "sobel", "zucker_hummel"):
                measure(scene, "gradient estimation", gradient, ["classification=post", f"gradient={gradient}"])
            measure(scene, "pre-classification (unshaded)", "pre", ["classification=pre", "shading=none"])
            measure(scene, "pre-classification (unshaded)", "pre_grey", ["classification=pre_grey", "shading=none"])
            measure(scene, "pre-classification (shaded, per frame)", "pre", ["classification=pre"])
            for resolution in (64, 128, 256, 512, 1024):
                measure(scene, "pre-integration table", f"{resolution}x{resolution}",
                        ["classification=preintegrated", "shading=none", f"preintegration.resolution={resolution}"])
            measure(scene, "shading", "off", ["classification=post", "shading=none"])
            measure(scene, "shading", "phong", ["classification=post"])
            # Shadows from a directional light (built once) and from the headlight (rebuilt every frame).
            light = "shading.light=[0.6,0.5,0.6]"
            measure(scene, "shadows", "off", ["classification=post", light, "shadows=false"])
            measure(scene, "shadows", "on", ["classification=post", light, "shadows=true"])
            for quality in ("medium", "low"):
                measure(scene, "shadows", quality, ["classification=post", light, f"shadows.quality={quality}"])
            measure(scene, "headlight shadows", "off", ["classification=post", "shadows=false"])
            measure(scene, "headlight shadows", "on", ["classification=post", "shadows=true"])
            measure(scene, "early ray termination", "off (1.0)", ["classification=post",
                                                                   "sampling.early_termination=1"])
            measure(scene, "early ray termination", "on (0.99)", ["classification=post",
                                                                  "sampling.early_termination=0.99"])
            measure(scene, "empty-space skipping", "off", ["classification=post", "sampling.empty_space_skipping=false"])
            measure(scene, "empty-space skipping", "on", ["classification=post", "sampling.empty_space_skipping=true"])
    columns = sorted({k for row in rows for k in row}, key=lambda k: (k not in (
        "scene", "stage", "setting", "seconds", "setup_seconds", "samples", "samples_skipped"), k))
    benchlib.write_csv(os.path.join(arguments.docs_dir, "costs.csv"), rows, columns)

    def pick(scene, stage, setting):
        return next(r for r in rows if r["scene"] == scene and r["stage"] == stage and r["setting"] == setting)

    sections = [f"Measured on {benchlib.machine()}; `./run bench costs` (all figures in `costs.csv`)."]
    for scene in SCENES:
        one_time = []

        def stage_row(label, stage, setting, name):
            row = pick(scene, stage, setting)
            one_time.append({"stage": label, "seconds": row.get(f"{name}_seconds", ""),
                             "bytes": row.get(f"{name}_bytes", ""), "per_frame": "every frame" if stage.endswith(
                                 "per frame)") or "headlight" in stage else "once"})

        for gradient in ("central", "sobel", "zucker_hummel"):
            stage_row(f"gradients, {gradient}", "gradient estimation", gradient, "gradients")
        for mode in ("pre", "pre_grey"):
            stage_row(f"pre-classification, {mode}, unshaded", "pre-classification (unshaded)", mode,
                      "preclassification")
        stage_row("pre-classification, pre, shaded by the headlight", "pre-classification (shaded, per frame)", "pre",
                  "preclassification")
        for resolution in (64, 128, 256, 512, 1024):
            stage_row(f"pre-integration table {resolution}x{resolution}", "pre-integration table",
                      f"{resolution}x{resolution}", "preintegration_table")
        stage_row("macrocells (8^3 min-max and distance map)", "shading", "phong", "macrocells")
        stage_row("classification table (1D)", "shading", "phong", "classification_table")
        for quality, setting in (("high", "on"), ("medium", "medium"), ("low", "low")):
            stage_row(f"light volume, directional light, quality {quality}", "shadows", setting, "light_volume")
        stage_row("light volume, headlight, quality high", "headlight shadows", "on", "light_volume")
        effects = []
        for stage, off, on in (("shading (Phong, per sample)", "off", "phong"),
                               ("shadows (directional light, high)", "off", "on"),
                               ("headlight shadows (light volume every frame)", "off", "on"),
                               ("early ray termination", "off (1.0)", "on (0.99)"),
                               ("empty-space skipping", "off", "on")):
            try:
                without, with_ = pick(scene, stage.split(" (")[0], off), pick(scene, stage.split(" (")[0], on)
            except StopIteration:
                continue
            effects.append({"effect": stage, "frame_off": without["seconds"], "frame_on": with_["seconds"],
                            "ratio": with_["seconds"] / without["seconds"], "samples_off": without["samples"],
                            "samples_on": with_["samples"]})
        sections += ["", f"### {scene}: one-time and per-frame stages", "",
                     benchlib.markdown_table(one_time, ["stage", "per_frame", "seconds", "bytes"],
                                             ["stage", "runs", "seconds", "bytes"],
                                             {"seconds": ".4f", "bytes": ","}),
                     "", f"### {scene}: effects on and off (frame time, samples classified)", "",
                     benchlib.markdown_table(effects, ["effect", "frame_off", "frame_on", "ratio", "samples_off",
                                                       "samples_on"],
                                             ["effect", "frame off (s)", "frame on (s)", "on / off", "samples off",
                                              "samples on"],
                                             {"frame_off": ".4f", "frame_on": ".4f", "ratio": ".2f",
                                              "samples_off": ",", "samples_on": ","})]
    benchlib.replace_section(os.path.join(arguments.docs_dir, "costs.md"), "costs", "\n".join(sections))
    print(f"wrote {arguments.docs_dir}/costs.csv and costs.md")


if __name__ == "__main__":
    main()
