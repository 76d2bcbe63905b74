// GigaVoxels in your own fragment shader: the whole program. A GPU producer (a lit ball), the
// minimal fragment shader of docs/glsl-api.md over a full-screen triangle, and the GL state such
// a pass needs: a vertex array, a framebuffer with colour and depth, the viewport, depth test and
// premultiplied-alpha blending over a background. The frame protocol feeds the cache from the
// shader's own rays until the view is complete; the image is written as a PNG.
//
//   embedding [OUT.png] [SIZE]      (default embedding.png, 256)
//
// Exit status: 0 done, 1 error, 77 no OpenGL 4.5 context on this machine.
#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/objects.hpp>  // gv::gl::Texture and the GL functions (glad)
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>
#include <gv/volume.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

// The data: a ball of radius 0.35, its colour in channel 0 (premultiplied by coverage, which
// ramps over one voxel at the surface) and its normal in channel 1 (the default layout's two
// RGBA8 channels). docs/tutorials/making-a-producer.md explains both functions.
class Ball final : public gv::GpuProducer {
public:
    std::string name() const override { return "embedding ball"; }
    std::string glsl() const override {
        return R"GLSL(
float ball_distance(vec3 p) { return length(p - vec3(0.5)) - 0.35; }

uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float d = ball_distance(boxMin + 0.5 * boxSize);
    float reach = 0.8660254 * boxSize + boxSize / float(GV_BRICK_SIZE);  // half diagonal + one voxel
    if (d > reach) return GV_ANSWER_EMPTY;
    if (d < -reach) {
        constantValue = packUnorm4x8(vec4(0.85, 0.55, 0.25, 1.0));
        return GV_ANSWER_CONSTANT;
    }
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float coverage = clamp(0.5 - ball_distance(p) / voxelSize, 0.0, 1.0);
    channels[0] = vec4(vec3(0.85, 0.55, 0.25) * coverage, coverage);
    channels[1] = vec4(normalize(p - vec3(0.5) + 1e-6) * 0.5 + 0.5, 1.0);
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
)GLSL";
    }
};

// One triangle that covers the viewport, from gl_VertexID alone (an empty vertex array).
const char* const kVertexShader = R"GLSL(
void main() {
    vec2 corner = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(corner, 0.0, 1.0);
}
)GLSL";

// The minimal fragment shader of docs/glsl-api.md, as printed there.
const char* const kFragmentShader = R"GLSL(
#include "gv/gigavoxels.glsl"

uniform mat4 u_tree_from_ndc;   // inverse(projection * view * model)
uniform mat4 u_clip_from_tree;  // projection * view * model
uniform vec2 u_inv_viewport;    // 1 / framebuffer size
layout(location = 0) out vec4 o_colour;

void main() {
    GvRay ray = gv_pixel_ray_with(gl_FragCoord.xy, u_tree_from_ndc, u_inv_viewport);
    GvMarchResult r = gv_cone_trace(ray);          // premultiplied colour, hitT
    if (r.color.a <= 0.0) discard;
    o_colour = r.color;                            // blend with GL_ONE, GL_ONE_MINUS_SRC_ALPHA
    gl_FragDepth = gv_window_depth_with(ray, r.hitT, u_clip_from_tree);
}
)GLSL";

int run(const std::string& outPath, int size) {
    // 1. A GL 4.5 context: headless here (EGL or OSMesa); in a windowed program, yours.
    auto context = gv::gl::Context::create();

    // 2. The volume and a program compiled with its defines (layout, shading, their hash).
    gv::VolumeDesc desc;
    desc.tree.maxDepth = 8;
    // The bricks a view needs grow with its pixels: 64 MiB per 256^2, at most 1 GiB (2048^2).
    // Too small a pool shows as FrameStats::starvedOnly and a warning with the size to ask for.
    const double pixels = double(size) * double(size) / (256.0 * 256.0);
    desc.tree.brickPoolBytes = size_t(std::min(1024.0, std::max(64.0, 64.0 * pixels))) << 20;
    desc.tree.nodePoolBytes = size_t(8) << 20;
    gv::Volume volume(desc, std::make_shared<Ball>());
    gv::gl::ShaderAssembler assembler;  // finds the installed GLSL
    const gv::gl::Defines defines = volume.glslDefines();
    gv::gl::Program program = gv::gl::buildGraphicsProgram(assembler.assembleText("embedding.vert", kVertexShader, defines),
                                                           assembler.assembleText("embedding.frag", kFragmentShader, defines));

    // 3. GL objects: an empty vertex array (core profile draws need one bound), a framebuffer
    // with an RGBA8 colour and a 32-bit float depth attachment.
    struct GlNames {  // deleted on every way out, an exception's included
        GLuint vao = 0, fbo = 0;
        ~GlNames() {
            glDeleteFramebuffers(1, &fbo);
            glDeleteVertexArrays(1, &vao);
        }
    } names;
    GLuint& vao = names.vao;
    GLuint& fbo = names.fbo;
    glCreateVertexArrays(1, &vao);
    gv::gl::Texture colour({GL_TEXTURE_2D, GL_RGBA8, size, size, 1, 1, GL_NEAREST, "embedding-colour"});
    gv::gl::Texture depth({GL_TEXTURE_2D, GL_DEPTH_COMPONENT32F, size, size, 1, 1, GL_NEAREST, "embedding-depth"});
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
    glNamedFramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, depth.id(), 0);
    if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw gv::Error(gv::ErrorCode::GlError, "the embedding framebuffer is incomplete");

    // 4. The camera: the volume is the unit cube of tree space, centred by the model matrix.
    gv::Camera camera;
    camera.model = glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f));
    camera.view = glm::lookAt(glm::vec3(0.9f, 0.7f, 1.9f), glm::vec3(0.0f), glm::vec3(0, 1, 0));
    camera.projection = glm::perspective(glm::radians(40.0f), 1.0f, 0.1f, 10.0f);
    const glm::mat4 clipFromTree = camera.projection * camera.view * camera.model;
    const glm::mat4 treeFromNdc = glm::inverse(clipFromTree);

    // 5. Frames: the shader's rays ask for what they miss, endFrame produces it. A real program
    // draws one frame per display refresh; this one stops when the view is complete, or when
    // the cache cannot hold it (starvedOnly), or after 100 frames.
    const float background[4] = {0.12f, 0.14f, 0.18f, 1.0f};
    const float farDepth = 1.0f;
    gv::FrameStats stats;
    int frames = 0;
    while (frames < 100) {
        volume.beginFrame(camera, size, size);  // binds the pools and the frame block
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glViewport(0, 0, size, size);
        glClearNamedFramebufferfv(fbo, GL_COLOR, 0, background);
        glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &farDepth);
        // gl_FragDepth: the volume hides and is hidden by GL geometry. A faint fragment (opacity
        // below 0.5 all along its ray, e.g. a silhouette's edge) has no hit and the far depth
        // 1.0: GL_LEQUAL keeps it over the cleared far plane, where GL_LESS would drop it.
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LEQUAL);
        glEnable(GL_BLEND);       // premultiplied colour over what the framebuffer holds
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        program.use();
        glUniformMatrix4fv(program.uniform("u_tree_from_ndc"), 1, GL_FALSE, glm::value_ptr(treeFromNdc));
        glUniformMatrix4fv(program.uniform("u_clip_from_tree"), 1, GL_FALSE, glm::value_ptr(clipFromTree));
        glUniform2f(program.uniform("u_inv_viewport"), 1.0f / float(size), 1.0f / float(size));
        glBindVertexArray(vao);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
        glDisable(GL_BLEND);
        glDisable(GL_DEPTH_TEST);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        stats = volume.endFrame();  // reads the requests, produces what they asked for
        ++frames;
        if (stats.converged || stats.starvedOnly) break;
    }
    gv::gl::checkGlError("embedding frames");
    std::printf("embedding: %s after %d frames, %u bricks in the cache (%s)\n",
                stats.converged ? "converged" : "not converged", frames, stats.slotsUsed, context->info().renderer.c_str());

    gv::writePng(outPath, gv::readTexture(colour));
    std::printf("embedding: wrote %s (%dx%d)\n", outPath.c_str(), size, size);
    return stats.converged ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "embedding.png";
    const int size = argc > 2 ? std::atoi(argv[2]) : 256;
    if (size < 16 || size > 2048) {
        std::fprintf(stderr, "embedding: SIZE must be 16..2048 pixels, not '%s'\n", argv[2]);
        return 1;
    }
    try {
        return run(out, size);
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "embedding: %s\n", e.what());
        return e.code() == gv::ErrorCode::NoContext ? 77 : 1;
    }
}
