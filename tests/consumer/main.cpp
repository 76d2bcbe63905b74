// A downstream program built against the installed package only. It
//   1. runs a compute shader that includes the installed layout header, and
//   2. draws a GigaVoxels volume through a proxy box with its own fragment shader, which
//      includes the installed public GLSL API (gv/gigavoxels.glsl) and feeds the cache through
//      Volume::beginFrame / endFrame until the image converges,
// then compares the proxy image with a golden image (argv[2]). It links the core component
// alone (find_package(gigavoxels COMPONENTS core)); data_check.cpp uses the data component.
#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>
#include <gv/volume.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cstdio>
#include <memory>

namespace {

// The producer of this program: a ball with a stripe pattern, and its normal.
class Ball final : public gv::GpuProducer {
public:
    std::string name() const override { return "consumer ball"; }
    std::string glsl() const override {
        return R"(
float ball_sdf(vec3 p) { return length(p - 0.5) - 0.35; }
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float d = ball_sdf(boxMin + 0.5 * boxSize), reach = 0.8660254 * boxSize + boxSize / 8.0;
    if (d > reach) return GV_ANSWER_EMPTY;
    if (d < -reach) { constantValue = packUnorm4x8(vec4(0.9, 0.6, 0.2, 1.0)); return GV_ANSWER_CONSTANT; }
    return GV_ANSWER_DATA;
}
void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float coverage = clamp(0.5 - ball_sdf(p) / voxelSize, 0.0, 1.0);
    vec3 colour = mix(vec3(0.9, 0.6, 0.2), vec3(0.2, 0.5, 0.9), step(0.5, fract(p.y * 8.0)));
    channels[0] = vec4(colour * coverage, coverage);
    channels[1] = vec4(normalize(p - 0.5 + 1e-6) * 0.5 + 0.5, 1.0);
    channels[2] = channels[3] = vec4(0.0);
})";
    }
};

const char* kProxyVert = R"(
layout(location = 0) in vec3 a_position;   // unit cube corner, tree space
uniform mat4 u_clip_from_tree;
void main() { gl_Position = u_clip_from_tree * vec4(a_position, 1.0); }
)";

// The user's fragment shader: one include, one ray, one trace.
const char* kProxyFrag = R"(
#include "gv/gigavoxels.glsl"
uniform mat4 u_tree_from_ndc;
uniform mat4 u_clip_from_tree;
uniform vec2 u_inv_viewport;
layout(location = 0) out vec4 o_colour;
void main() {
    GvRay ray = gv_pixel_ray_with(gl_FragCoord.xy, u_tree_from_ndc, u_inv_viewport);
    GvMarchResult r = gv_cone_trace(ray);
    // The box's footprint is tinted so the proxy shows; the voxels' depth where they are hit.
    o_colour = vec4(r.color.rgb + (1.0 - r.color.a) * vec3(0.16, 0.18, 0.22), 1.0);
    gl_FragDepth = r.hitT < 0.0 ? gl_FragCoord.z : gv_window_depth_with(ray, r.hitT, u_clip_from_tree);
}
)";

int computeCheck(gv::gl::ProgramCache& programs) {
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
    const uint8_t* p = pixels.pixel(0, 0);  // uv = (0.5/64, 63.5/64), blue = 1
    if (p[2] != 255 || p[0] > 3 || p[1] < 250) {
        std::fprintf(stderr, "consumer: unexpected compute pixel %d %d %d\n", p[0], p[1], p[2]);
        return 1;
    }
    return 0;
}

gv::Image drawProxyBox(int size) {
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 8;
    desc.tree.brickPoolBytes = size_t(16) << 20;
    desc.tree.nodePoolBytes = size_t(1) << 20;
    gv::Volume volume(desc, std::make_shared<Ball>());

    gv::gl::ShaderAssembler assembler;
    const gv::gl::Defines defines = volume.glslDefines();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(assembler.assembleText("consumer_proxy.vert", kProxyVert, defines),
                                                           assembler.assembleText("consumer_proxy.frag", kProxyFrag, defines));
    // The proxy: the unit cube of tree space, placed in the world by a model matrix.
    const float corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
    const uint32_t faces[36] = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    gv::gl::Buffer vertices({sizeof corners, gv::gl::BufferMapping::None, false, corners, false, "proxy-vertices"});
    gv::gl::Buffer indices({sizeof faces, gv::gl::BufferMapping::None, false, faces, false, "proxy-indices"});
    GLuint vao = 0, fbo = 0;
    glCreateVertexArrays(1, &vao);
    glVertexArrayVertexBuffer(vao, 0, vertices.id(), 0, 3 * sizeof(float));
    glVertexArrayElementBuffer(vao, indices.id());
    glEnableVertexArrayAttrib(vao, 0);
    glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, 0, 0);
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, size, size, 1, 1, GL_NEAREST, "proxy-colour"});
    gv::gl::Texture depth({GL_TEXTURE_2D, GL_DEPTH_COMPONENT32F, size, size, 1, 1, GL_NEAREST, "proxy-depth"});
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depth.id(), 0);

    gv::Camera camera;
    camera.model = glm::rotate(glm::mat4(1.0f), glm::radians(25.0f), glm::vec3(0, 1, 0)) *
                   glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f));
    camera.view = glm::lookAt(glm::vec3(0.4f, 0.6f, 2.2f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
    camera.projection = glm::perspective(glm::radians(40.0f), 1.0f, 0.1f, 10.0f);
    const glm::mat4 clipFromTree = camera.projection * camera.view * camera.model;
    const glm::mat4 treeFromNdc = glm::inverse(clipFromTree);

    gv::FrameStats stats;
    int frame = 0;
    for (; frame < 100; ++frame) {
        volume.beginFrame(camera, size, size);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glViewport(0, 0, size, size);
        const float background[4] = {0.1f, 0.1f, 0.1f, 1.0f};
        const float far = 1.0f;
        glClearNamedFramebufferfv(fbo, GL_COLOR, 0, background);
        glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &far);
        // Back faces: the box is drawn even with the camera inside it; the ray itself starts at
        // the box (or the near plane) because gv_pixel_ray_with clips it to the unit cube.
        glEnable(GL_CULL_FACE);
        glCullFace(GL_FRONT);
        glEnable(GL_DEPTH_TEST);
        program.use();
        glUniformMatrix4fv(program.uniform("u_clip_from_tree"), 1, GL_FALSE, glm::value_ptr(clipFromTree));
        glUniformMatrix4fv(program.uniform("u_tree_from_ndc"), 1, GL_FALSE, glm::value_ptr(treeFromNdc));
        glUniform2f(program.uniform("u_inv_viewport"), 1.0f / float(size), 1.0f / float(size));
        glBindVertexArray(vao);
        glDrawElements(GL_TRIANGLES, 36, GL_UNSIGNED_INT, nullptr);
        glDisable(GL_CULL_FACE);
        glDisable(GL_DEPTH_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        stats = volume.endFrame();
        if (stats.converged) break;
    }
    gv::gl::checkGlError("proxy box frames");
    glDeleteFramebuffers(1, &fbo);
    glDeleteVertexArrays(1, &vao);
    std::printf("consumer: proxy box converged=%d after %d frames, cache %u bricks\n", int(stats.converged), frame + 1,
                stats.slotsUsed);
    if (!stats.converged) throw gv::Error(gv::ErrorCode::BadArgument, "the proxy-box frames did not converge");
    return gv::readTexture(colour);
}

} // namespace

int main(int argc, char** argv) {
    const char* out = argc > 1 ? argv[1] : "consumer.png";
    const char* golden = argc > 2 ? argv[2] : nullptr;
    try {
        auto context = gv::gl::Context::create();
        gv::gl::ShaderAssembler assembler;
        gv::gl::ProgramCache programs(assembler);
        if (computeCheck(programs) != 0) return 1;
        const gv::Image image = drawProxyBox(96);
        gv::writePng(out, image);
        std::printf("consumer: %s on %s wrote %s\n", gv::gl::backendName(context->backend()),
                    context->info().renderer.c_str(), out);
        if (golden) {
            const gv::ImageDiff d = gv::compareImages(image, gv::readPng(golden));
            std::printf("consumer: against %s: max %d, mean %.4f steps\n", golden, d.maxAbs, d.meanAbs);
            // Thresholds: the same GLSL on the same Mesa gives the same image; small drift for
            // other llvmpipe builds is allowed, a broken include or proxy is far beyond.
            if (d.meanAbs > 0.5 || d.maxAbs > 64) {
                std::fprintf(stderr, "consumer: proxy image differs from %s (mean > 0.5 or max > 64)\n", golden);
                return 1;
            }
        }
        return 0;
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return e.code() == gv::ErrorCode::NoContext ? 77 : 1;
    }
}
