// OSMesa: Mesa's off-screen contexts. Rendering goes to framebuffer objects, so the context's own buffer is 1x1.
#include <string>
#include <vector>

#include <GL/osmesa.h>

#include <volren/core/error.h>

#include "contexts.h"

namespace volren::gl {

namespace {

class OsmesaContext final : public GlContext {
public:
    OsmesaContext() {
        // A 4.5 core profile must be asked for explicitly, or OSMesa gives an old compatibility context.
        const int attributes[] = {OSMESA_FORMAT,
                                  OSMESA_RGBA,
                                  OSMESA_DEPTH_BITS,
                                  0,
                                  OSMESA_STENCIL_BITS,
                                  0,
                                  OSMESA_ACCUM_BITS,
                                  0,
                                  OSMESA_PROFILE,
                                  OSMESA_CORE_PROFILE,
                                  OSMESA_CONTEXT_MAJOR_VERSION,
                                  4,
                                  OSMESA_CONTEXT_MINOR_VERSION,
                                  5,
                                  0};
        context_ = OSMesaCreateContextAttribs(attributes, nullptr);
        if (!context_) throw Error("osmesa: cannot create an OpenGL 4.5 core context");
        make_current();
    }
    ~OsmesaContext() override {
        if (context_) OSMesaDestroyContext(context_);
    }
    void make_current() override {
        if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1))
            throw Error("osmesa: cannot make the context current");
    }
    Procedure procedure(const char* name) const override {
        return reinterpret_cast<Procedure>(OSMesaGetProcAddress(name));
    }
    GlContextKind kind() const override { return GlContextKind::osmesa; }
    std::string description() const override { return "osmesa"; }

private:
    OSMesaContext context_ = nullptr;
    std::vector<unsigned char> buffer_ = std::vector<unsigned char>(4);
};

}  // namespace

std::unique_ptr<GlContext> create_osmesa_context() {
    return std::make_unique<OsmesaContext>();
}

}  // namespace volren::gl
