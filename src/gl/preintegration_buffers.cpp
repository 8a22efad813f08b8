#include "preintegration_buffers.h"

#include <vector>

#include <glm/vec4.hpp>

namespace volren::gl {

void PreintegrationBuffers::upload(const PreintegrationTable& table, GLint integrals_unit, GLint correction_unit) {
    // Per node, four texels: hi and lo of (extinction, colour x extinction), the shape of the cell after it, the
    // opaque measures.
    const auto& nodes = table.integral_nodes();
    std::vector<glm::vec4> integrals;
    integrals.reserve(nodes.size() * 4);
    for (const PreintegrationTable::IntegralNode& node : nodes) {
        const glm::dvec4 exact(node.extinction, node.colour_extinction);
        const glm::vec4 hi(exact);
        integrals.push_back(hi);
        integrals.emplace_back(exact - glm::dvec4(hi));
        integrals.emplace_back(node.shape);
        integrals.emplace_back(node.opaque, node.opaque_colour);
    }
    const std::size_t n = table.resolution();
    std::vector<glm::vec4> correction(n * n);
    for (std::size_t back = 0; back < n; ++back)
        for (std::size_t front = 0; front < n; ++front)
            correction[back * n + front] = glm::vec4(table.colour_correction(front, back), 0.0f);
    fill_buffer_texture(gl_, integrals_, GL_RGBA32F, integrals.data(), integrals.size() * sizeof(glm::vec4),
                        integrals_unit);
    fill_buffer_texture(gl_, correction_, GL_RGBA32F, correction.data(), correction.size() * sizeof(glm::vec4),
                        correction_unit);
    const double range = table.value_max() - table.value_min();
    value_min_ = float(table.value_min());
    nodes_per_value_ = float(double(PreintegrationTable::integral_intervals) / range);
    entries_per_value_ = float(double(n - 1) / range);
    depth_per_extinction_ = float(table.depth_per_extinction());
    resolution_ = int(n);
    check_error(gl_, "uploading the pre-integration buffers");
}

void PreintegrationBuffers::bind(const Program& program, GLint integrals_unit, GLint correction_unit) const {
    gl_.ActiveTexture(GL_TEXTURE0 + integrals_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, integrals_.texture);
    gl_.ActiveTexture(GL_TEXTURE0 + correction_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, correction_.texture);
    gl_.Uniform1i(program.uniform("preintegration_integrals"), integrals_unit);
    gl_.Uniform1i(program.uniform("preintegration_correction"), correction_unit);
    gl_.Uniform4f(program.uniform("preintegration_mapping"), value_min_, nodes_per_value_, entries_per_value_,
                  depth_per_extinction_);
    gl_.Uniform2i(program.uniform("preintegration_sizes"), int(PreintegrationTable::integral_intervals), resolution_);
}

}  // namespace volren::gl
