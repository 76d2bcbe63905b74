// Renders one compute-shader image with the installed library and writes it as a PNG.
// The GLSL include comes from the installed share/gigavoxels/glsl (or the embedded copy).
#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>

#include <cstdio>

int main(int argc, char** argv) {
    const char* out = argc > 1 ? argv[1] : "consumer.png";
    try {
        auto context = gv::gl::Context::create();
        gv::gl::ShaderAssembler assembler;
        gv::gl::ProgramCache programs(assembler);
        const gv::gl::Program& program = programs.computeFromText("consumer.comp", R"(
#include "gv/layout.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba8, binding = 0) uniform writeonly image2D u_out;
void main() {
    vec2 uv = (vec2(gl_GlobalInvocationID.xy) + 0.5) / vec2(imageSize(u_out));
    // GV_NODE_WORDS comes from the installed layout header: 2 nodes words -> green channel 1.
    imageStore(u_out, ivec2(gl_GlobalInvocationID.xy), vec4(uv, float(GV_NODE_WORDS) * 0.5, 1.0));
})");
        gv::gl::Texture image({GL_TEXTURE_2D, GL_RGBA8, 64, 64, 1, 1, GL_NEAREST, "consumer"});
        program.use();
        image.bindImage(0, GL_WRITE_ONLY);
        glDispatchCompute(8, 8, 1);
        glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
        const gv::Image pixels = gv::readTexture(image);
        gv::writePng(out, pixels);
        // Top-left pixel: uv = (0.5/64, 63.5/64), blue = 1.
        const uint8_t* p = pixels.pixel(0, 0);
        if (p[2] != 255 || p[0] > 3 || p[1] < 250) {
            std::fprintf(stderr, "unexpected pixel %d %d %d\n", p[0], p[1], p[2]);
            return 1;
        }
        std::printf("consumer: %s on %s wrote %s\n", gv::gl::backendName(context->backend()),
                    context->info().renderer.c_str(), out);
        return 0;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return e.code() == gv::ErrorCode::NoContext ? 77 : 1;
    }
}
