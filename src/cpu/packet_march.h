#pragma once
// Internal: the SIMD packet kernel. One tile's rays are marched a packet at a time, one ray per SIMD lane (8 lanes
// on AVX2, 16 on AVX-512, picked at run time by Google Highway), each lane at its own sample; a lane whose ray has
// finished takes the tile's next ray. Each lane computes exactly what the scalar kernel (raycaster.cpp) computes
// for its ray, in the same order of operations, so the image is bit-identical to the scalar one (tested by
// tests/cpu/packet_kernel_test.cpp); the scalar kernel stays the reference and renders what the packets do not.

#include <string>

#include <glm/vec3.hpp>

#include <volren/core/camera.h>
#include <volren/core/image.h>

#include "kernel_choice.h"
#include "ray_march.h"

namespace volren::cpu {

/// The packet kernel marches post-classified, 1D, trilinear, emission-absorption frames without shadows (shaded or
/// not, grey or colour, with skipping and early termination); every other frame, and any frame when
/// force_scalar is set or the CPU has no SIMD target Highway builds for, takes the scalar kernel.
KernelChoice choose_kernel(const CpuRaycasterData& data, bool shadowed, bool force_scalar);

/// What the packet kernel reads for one frame.
struct PacketFrame {
    const CpuRaycasterData& data;
    const ShadingTerms& terms;
    const CameraRays& rays;
    glm::vec3 background;
};

/// Marches every ray of the rectangle with the packet kernel (choose_kernel(...).packets must be true) and writes
/// their pixels.
void march_tile_packets(const PacketFrame& frame, const PixelRect& rect, Image& image, TileCounts& counts);

}  // namespace volren::cpu
