#pragma once
// How a frame is to be rendered, beside what (the scene) and from where (the camera).

#include <atomic>
#include <functional>
#include <vector>

namespace volren {

struct RenderOptions {
    /// CPU worker threads; 0 means all cores. The image is bit-identical for any count. The GL renderers draw on
    /// the GPU from the context's thread and ignore it.
    int threads = 0;
    /// Called with the fraction of the frame done (cpu: of its tiles, from worker threads, serialised by the
    /// caller's own means; GL: once, with 1, when the frame is read back).
    std::function<void(double fraction_done)> progress;
    /// When non-null: the CPU renderer checks it before each tile, the GL ones before drawing; once it reads true
    /// the rest of the frame is skipped and render() returns early with those pixels left at (0,0,0,0). The caller
    /// owns the flag and knows it abandoned the frame (the viewer's progressive refinement drops a frame in
    /// progress this way when the view changes).
    const std::atomic<bool>* cancel = nullptr;
    /// When non-null (cpu): resized to width x height, row by row from the top, each pixel the world distance along
    /// its ray from the ray's origin to the first isosurface crossing (optics isosurface), +inf where there is none
    /// (and for every other optical model).
    std::vector<float>* depth = nullptr;
};

}  // namespace volren
