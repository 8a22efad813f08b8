#pragma once
// Internal: a PreintegrationTable on the GPU for shaders/preintegration.glsl, shared by gl3d and glray, so that
// both evaluate a segment as the CPU does (PreintegrationTable::segment): the fine antiderivatives of extinction
// and colour x extinction (doubles as float pairs, hi + lo, so that differences near each other keep their
// digits), their point values, the opaque ranges' measures, and the per-entry self-attenuation correction.

#include <glad/gl.h>

#include <volren/core/preintegration_table.h>

#include "gl_program.h"
#include "gl_resources.h"

namespace volren::gl {

class PreintegrationBuffers {
public:
    explicit PreintegrationBuffers(const GladGLContext& gl) : gl_(gl) {}
    ~PreintegrationBuffers() {
        delete_buffer_texture(gl_, integrals_);
        delete_buffer_texture(gl_, correction_);
    }
    PreintegrationBuffers(const PreintegrationBuffers&) = delete;
    PreintegrationBuffers& operator=(const PreintegrationBuffers&) = delete;

    /// Uploads the table's antiderivatives and corrections (replacing earlier ones), bound on the two units.
    void upload(const PreintegrationTable& table, GLint integrals_unit, GLint correction_unit);
    /// Binds both buffer textures to their units and sets preintegration.glsl's uniforms in `program` (in use).
    void bind(const Program& program, GLint integrals_unit, GLint correction_unit) const;

private:
    const GladGLContext& gl_;
    BufferTexture integrals_, correction_;
    float value_min_ = 0.0f, nodes_per_value_ = 0.0f, entries_per_value_ = 0.0f, depth_per_extinction_ = 0.0f;
    int resolution_ = 0;
};

}  // namespace volren::gl
