#!/usr/bin/python3
"""Side by side with VTK: volren's cpu and gl3d renderers against vtkFixedPointVolumeRayCastMapper and
vtkGPUVolumeRayCastMapper (Debian's VTK 9.1, through bench/peer_vtk), on the same volume, transfer function,
opacity unit distance, camera, image size and sample distance.

Usage: bench/vtk_race.py BUILD_DIR DOCS_DIR [--rounds 3] [--cpu-only]   (./run bench vtk; runs under the Xvfb
display that ./run starts, since Debian's VTK renders through GLX). --cpu-only leaves out the GL renderers.

volren's cpu renderer runs twice: with its SIMD packet kernel (the default) and with --cpu-kernel scalar (the
reference kernel, the same image), so that the table shows what the packets buy on this machine. Time to first
image is the set-up and the first frame (volren: setup_seconds + the first frame; VTK: its first render, which
builds its gradient and shading tables); loading is left out, as both read the volume through volren's readers.

The four renderers run in alternating rounds (volren cpu, VTK fixed point, volren gl3d, VTK GPU, then again), each
round rendering 3 timed frames after its set-up; a renderer's time is the median over all its timed frames, so
that a slow moment of the shared machine does not land on one renderer only. The GL renderers of both run on the
same Mesa (llvmpipe here). Each image is compared with the converged reference of bench/accuracy.py at the same
size (post, Catmull-Rom, 1/16 voxel, no early termination). Writes DOCS_DIR/vtk_race.csv and the table in
DOCS_DIR/vtk-race.md between its markers.
"""
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib  # noqa: E402
import accuracy  # noqa: E402

CASES = [
    # (scene key in accuracy.SCENES, case name, overrides)
    ("engine_like", "engine_like 512x512 shaded", []),
    ("engine_like", "engine_like 512x512 unshaded", ["shading=none"]),
    ("mni_head", "MNI head 512x512 shaded", []),
    # Soft tissue faintly visible, bone brighter, nothing opaque: long rays, little early termination.
    ("mni_head", "MNI head 512x512 transparent unshaded",
     ["shading=none", 'transfer_function.points=[{"value":0,"rgb":[0,0,0],"alpha":0},'
      '{"value":40,"rgb":[0.9,0.6,0.5],"alpha":0},{"value":120,"rgb":[0.9,0.7,0.6],"alpha":0.04},'
      '{"value":255,"rgb":[1,1,1],"alpha":0.25}]']),
]
SIZE = 512


def main():
    def options(parser):
        parser.add_argument("--rounds", type=int, default=3)
        parser.add_argument("--cpu-only", action="store_true")

    arguments = benchlib.parse_arguments(__doc__, options)
    if not os.environ.get("DISPLAY"):
        sys.exit("bench: vtk_race.py needs an X display for VTK (./run bench vtk starts Xvfb)")
    volren = benchlib.Volren(arguments.build_dir)
    threads = os.cpu_count()
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for scene_key, case, extra in CASES:
            scene = accuracy.SCENES[scene_key]["path"]
            size_sets = [f"image.width={SIZE}", f"image.height={SIZE}"]
            sets = size_sets + extra
            # The reference at this size, with the case's own shading.
            accuracy.SIZE = SIZE
            reference_sets = accuracy.common_sets() + extra + ["renderer=cpu", "classification=post",
                                                                "filter=catmull_rom", "sampling.early_termination=1",
                                                                "sampling.step=0.0625"]
            reference_path = os.path.join(work, "reference.exr")
            print(f"[{case}] reference ...", flush=True)
            volren.render(scene, reference_path, reference_sets, repeat=1)
            reference = benchlib.read_rgb(reference_path)
            runners = {
                "volren cpu": lambda out: volren.render(scene, out, sets + ["renderer=cpu"], repeat=3, threads=threads),
                "volren cpu, scalar kernel": lambda out: volren.render(scene, out, sets + ["renderer=cpu"], repeat=3,
                                                                       threads=threads,
                                                                       options=["--cpu-kernel", "scalar"]),
                "vtkFixedPointVolumeRayCastMapper": lambda out: volren.peer(scene, out, sets, "fixed", 3, threads),
            }
            if not arguments.cpu_only:
                runners["volren gl3d"] = lambda out: volren.render(scene, out, sets + ["renderer=gl3d"], repeat=3)
                runners["vtkGPUVolumeRayCastMapper"] = lambda out: volren.peer(scene, out, sets, "gpu", 3)
            frames = {name: [] for name in runners}
            first_images = {name: [] for name in runners}
            errors = {}
            details = {}
            for round_index in range(arguments.rounds):
                for name, run in runners.items():
                    output = os.path.join(work, name.replace(" ", "_") + ".exr")
                    stats = run(output)
                    frames[name] += stats["frame_seconds"]
                    first_images[name].append(stats["first_frame_seconds"] if "first_frame_seconds" in stats
                                              else stats["setup_seconds"] + stats["frame_seconds"][0])
                    details[name] = stats
                    if round_index == 0:
                        errors[name] = benchlib.compare(benchlib.read_rgb(output), reference)
                    print(f"  round {round_index + 1} {name:34s} {statistics.median(stats['frame_seconds']):.4f} s",
                          flush=True)
            medians = {name: statistics.median(values) for name, values in frames.items()}
            for name in runners:
                peer_name = {"volren cpu": "vtkFixedPointVolumeRayCastMapper",
                             "volren cpu, scalar kernel": "vtkFixedPointVolumeRayCastMapper",
                             "volren gl3d": "vtkGPUVolumeRayCastMapper"}.get(name)
                first_image = statistics.median(first_images[name])
                row = {"case": case, "renderer": name, "seconds": medians[name], "frames": len(frames[name]),
                       "first_image_seconds": first_image,
                       "kernel": details[name].get("kernel", ""),
                       **errors[name],
                       "speedup_vs_peer": (medians[peer_name] / medians[name]) if peer_name else "",
                       "first_image_vs_peer": (statistics.median(first_images[peer_name]) / first_image
                                               if peer_name else ""),
                       "gl_renderer": details[name].get("gl_renderer", details[name].get("gl", {}).get("gl_renderer",
                                                                                                       "")).strip()}
                rows.append(row)
    columns = ["case", "renderer", "seconds", "frames", "first_image_seconds", "kernel", "rmse", "max_error", "ssim",
               "speedup_vs_peer", "first_image_vs_peer", "gl_renderer"]
    benchlib.write_csv(os.path.join(arguments.docs_dir, "vtk_race.csv"), rows, columns)
    table = benchlib.markdown_table(rows, ["case", "renderer", "seconds", "first_image_seconds", "rmse", "max_error",
                                           "ssim", "speedup_vs_peer", "first_image_vs_peer"],
                                    ["case", "renderer", "median frame (s)", "time to first image (s)", "RMSE", "max",
                                     "SSIM", "frame speed-up over the VTK peer", "first image, speed-up"],
                                    {"seconds": ".4f", "first_image_seconds": ".3f", "rmse": ".4f",
                                     "max_error": ".3f", "ssim": ".4f", "speedup_vs_peer": ".2f",
                                     "first_image_vs_peer": ".2f"})
    kernels = sorted({row["kernel"] for row in rows if row["kernel"]})
    benchlib.replace_section(os.path.join(arguments.docs_dir, "vtk-race.md"), "vtk race",
                             f"Measured on {benchlib.machine()}; `./run bench vtk"
                             f"{' --cpu-only' if arguments.cpu_only else ''}` ({arguments.rounds} alternating "
                             f"rounds of 3 frames each; {threads} threads; cpu kernels: {'; '.join(kernels)}"
                             + ("" if arguments.cpu_only else
                                f"; GL renderers on {rows[3]['gl_renderer'] or 'Mesa'}") + ").\n\n" + table)
    print(table)


if __name__ == "__main__":
    main()
