#include "preintegration_buffers.h"

#include <vector>

#include <glm/vec4.hpp>

#include "gl_resources.h"

namespace volren::gl {

void PreintegrationBuffers::upload(const PreintegrationTable& table, GLint integrals_unit, GLint correction_unit) {
    release();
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
    const std::vector<glm::vec4>* data[2] = {&integrals, &correction};
    const GLint units[2] = {integrals_unit, correction_unit};
    for (int b = 0; b < 2; ++b) {
        gl_.GenBuffers(1, &buffers_[b]);
        gl_.BindBuffer(GL_TEXTURE_BUFFER, buffers_[b]);
        gl_.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(data[b]->size() * sizeof(glm::vec4)), data[b]->data(),
                       GL_STATIC_DRAW);
        gl_.ActiveTexture(GL_TEXTURE0 + units[b]);
        gl_.GenTextures(1, &textures_[b]);
        gl_.BindTexture(GL_TEXTURE_BUFFER, textures_[b]);
        gl_.TexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, buffers_[b]);
    }
    gl_.BindBuffer(GL_TEXTURE_BUFFER, 0);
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
    gl_.BindTexture(GL_TEXTURE_BUFFER, textures_[0]);
    gl_.ActiveTexture(GL_TEXTURE0 + correction_unit);
    gl_.BindTexture(GL_TEXTURE_BUFFER, textures_[1]);
    gl_.Uniform1i(program.uniform("preintegration_integrals"), integrals_unit);
    gl_.Uniform1i(program.uniform("preintegration_correction"), correction_unit);
    gl_.Uniform4f(program.uniform("preintegration_mapping"), value_min_, nodes_per_value_, entries_per_value_,
                  depth_per_extinction_);
    gl_.Uniform2i(program.uniform("preintegration_sizes"), int(PreintegrationTable::integral_intervals), resolution_);
}

void PreintegrationBuffers::release() {
    for (int b = 0; b < 2; ++b) {
        if (textures_[b] && gl_.DeleteTextures) gl_.DeleteTextures(1, &textures_[b]);
        if (buffers_[b] && gl_.DeleteBuffers) gl_.DeleteBuffers(1, &buffers_[b]);
        textures_[b] = buffers_[b] = 0;
    }
}

} // namespace volren::gl
