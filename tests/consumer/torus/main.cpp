// Downstream test of GigaVoxels-GL, written by a newcomer from the installed docs and headers
// only (share/doc/gigavoxels, include/gv, share/gigavoxels/glsl; nothing of the source tree):
// a GPU torus producer, a user fragment shader (full-screen triangle) driven through
// beginFrame / draw / endFrame, compared with the library's compute renderer.
// Pass: mean absolute difference <= 1 step (of 255, over RGBA) and no pixel off by more than 8
// steps. The right path gives max 1; straight-alpha blending (GL_SRC_ALPHA) gave mean 0.37 but
// 230 pixels over 8, which the mean alone let through.
#include <gv/error.hpp>
#include <gv/gl/context.hpp>
#include <gv/gl/gl.hpp>
#include <gv/gl/objects.hpp>
#include <gv/gl/shader.hpp>
#include <gv/image.hpp>
#include <gv/producer.hpp>
#include <gv/volume.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

namespace {

constexpr int kWidth = 512, kHeight = 512;  // the size users see: specks hide at 128^2
constexpr int kMaxFrames = 200;  // bound on the beginFrame/endFrame loop

// ---- The producer ---------------------------------------------------------------------------
// Torus in the xz plane of tree space, centred at u_centre; exact SDF (Lipschitz 1).
const char* const kTorusGlsl = R"glsl(
uniform vec3 u_centre;
uniform float u_major;       // ring radius
uniform float u_minor;       // tube radius
uniform float u_ramp_offset; // -0.25: the one-voxel opacity ramp just inside the surface

float torus_sdf(vec3 p) {
    vec3 q = p - u_centre;
    vec2 t = vec2(length(q.xz) - u_major, q.y);
    return length(t) - u_minor;
}

// Straight colour: hue by the angle around the ring (smooth, so every level pre-filters it).
vec3 torus_colour(vec3 p) {
    vec3 q = p - u_centre;
    float phi = atan(q.z, q.x);
    return vec3(0.55) + 0.4 * cos(phi + vec3(0.0, 2.0944, 4.1888));
}

// Node oracle. Empty only when the whole box grown by one parent voxel (2 voxels of this
// level) plus one voxel of margin lies outside the surface: then neither this brick (border
// included) nor the parent's voxels near the box hold anything (the coverage ramp is inside
// the surface). Everything else is DATA (the colour varies, so no constant interior).
uint gv_produce_node(vec3 boxMin, float boxSize, uint level, out uint constantValue) {
    constantValue = 0u;
    float voxel = boxSize / float(GV_BRICK_SIZE);
    vec3 centre = boxMin + 0.5 * boxSize;
    float reach = sqrt(3.0) * (0.5 * boxSize + 3.0 * voxel);
    if (torus_sdf(centre) > reach) return GV_ANSWER_EMPTY;
    return GV_ANSWER_DATA;
}

void gv_produce_voxel(vec3 p, float voxelSize, uint level, out vec4 channels[4]) {
    float d = torus_sdf(p);
    float coverage = clamp(u_ramp_offset - d / voxelSize, 0.0, 1.0);
    vec3 q = p - u_centre;
    vec2 xz = length(q.xz) > 1e-6 ? normalize(q.xz) : vec2(1.0, 0.0);
    vec3 ring = vec3(xz.x, 0.0, xz.y) * u_major;       // nearest point of the core circle
    vec3 n = q - ring;
    n = length(n) > 1e-6 ? normalize(n) : vec3(0.0, 1.0, 0.0);
    channels[0] = vec4(torus_colour(p) * coverage, coverage);  // premultiplied colour + opacity
    channels[1] = vec4(n * 0.5 + 0.5, 1.0);                    // stored normal (channel 1)
    channels[2] = vec4(0.0);
    channels[3] = vec4(0.0);
}
)glsl";

class TorusGpuProducer final : public gv::GpuProducer {
public:
    std::string name() const override { return "torus (GPU)"; }
    std::string glsl() const override { return kTorusGlsl; }
    void setUniforms(const gv::gl::Program& program) const override {
        glUniform3fv(program.uniform("u_centre"), 1, &centre_.x);
        glUniform1f(program.uniform("u_major"), major_);
        glUniform1f(program.uniform("u_minor"), minor_);
        glUniform1f(program.uniform("u_ramp_offset"), -0.25f);
    }

private:
    glm::vec3 centre_{0.5f};
    float major_ = 0.3f;
    float minor_ = 0.12f;
};

// ---- The user's shaders ---------------------------------------------------------------------
const char* const kVertexGlsl = R"glsl(
// Full-screen triangle from gl_VertexID (no vertex buffer; an empty VAO is bound).
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));  // (0,0) (2,0) (0,2)
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)glsl";

const char* const kFragmentGlsl = R"glsl(
#include "gv/gigavoxels.glsl"
layout(location = 0) out vec4 o_colour;
void main() {
    GvRay ray = gv_pixel_ray(gl_FragCoord.xy);   // the frame block's camera (beginFrame)
    vec4 c = vec4(0.0);
    if (ray.tMin < ray.tMax) c = gv_cone_trace(ray).color;  // premultiplied
    o_colour = c;                                 // blended ONE, ONE_MINUS_SRC_ALPHA over 0
}
)glsl";

struct Diff {
    double mean = 0.0;
    int max = 0;
    size_t over8 = 0;
};

Diff compare(const gv::Image& a, const gv::Image& b) {
    Diff d;
    double sum = 0.0;
    const size_t pixels = size_t(a.width) * size_t(a.height);
    for (size_t i = 0; i < pixels; ++i) {
        int worst = 0;
        for (int c = 0; c < 4; ++c) {
            const int v = std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
            sum += v;
            worst = std::max(worst, v);
        }
        d.max = std::max(d.max, worst);
        if (worst > 8) ++d.over8;
    }
    d.mean = sum / double(pixels * 4);
    return d;
}

int run(const std::string& prefix) {
    gv::Camera camera;  // tree space [0,1]^3 -> world [-1,1]^3
    camera.model = glm::translate(glm::mat4(1.0f), glm::vec3(-1.0f)) * glm::scale(glm::mat4(1.0f), glm::vec3(2.0f));
    camera.view = glm::lookAt(glm::vec3(1.5f, 1.1f, 2.6f), glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
    camera.projection = glm::perspective(glm::radians(40.0f), float(kWidth) / float(kHeight), 0.05f, 20.0f);

    gv::VolumeDesc desc;        // octree, 8^3 bricks, colour + stored normal
    desc.tree.maxDepth = 8;     // 2048^3 virtual voxels
    desc.tree.brickPoolBytes = size_t(256) << 20;  // 512^2 of this view holds about 14 000 bricks
    if (std::getenv("TORUS_VALIDATE")) desc.validateProducers = true;
    auto producer = std::make_shared<TorusGpuProducer>();

    gv::RenderOptions options;  // same options for both paths

    // ---- 1. The user's fragment shader through the frame protocol ----------------------------
    gv::Image mine;
    {
        gv::Volume volume(desc, producer);
        gv::gl::ShaderAssembler assembler;  // finds the installed GLSL
        const gv::gl::Defines defines = volume.glslDefines();
        gv::gl::Program program = gv::gl::buildGraphicsProgram(
            assembler.assembleText("torus.vert", kVertexGlsl, defines),
            assembler.assembleText("torus.frag", kFragmentGlsl, defines));

        gv::gl::TextureDesc td;
        td.target = GL_TEXTURE_2D;
        td.format = GL_RGBA8;
        td.width = kWidth;
        td.height = kHeight;
        td.label = "torus colour";
        gv::gl::Texture colour(td);

        GLuint fbo = 0, vao = 0;
        glCreateFramebuffers(1, &fbo);
        glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour.id(), 0);
        glNamedFramebufferDrawBuffer(fbo, GL_COLOR_ATTACHMENT0);
        if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            std::fprintf(stderr, "framebuffer incomplete\n");
            return 1;
        }
        glCreateVertexArrays(1, &vao);

        gv::FrameStats s;
        int frames = 0;
        do {
            volume.beginFrame(camera, kWidth, kHeight, options);
            // Explicit state for our draw, every frame (production between frames runs the
            // library's own passes; we assume nothing survives them).
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            glViewport(0, 0, kWidth, kHeight);
            glDisable(GL_DEPTH_TEST);
            glDisable(GL_CULL_FACE);
            glDisable(GL_SCISSOR_TEST);
            glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
            const GLfloat clear[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // transparent black, like the target
            glClearNamedFramebufferfv(fbo, GL_COLOR, 0, clear);
            glEnable(GL_BLEND);
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);  // premultiplied "over"
            program.use();
            glBindVertexArray(vao);
            glDrawArrays(GL_TRIANGLES, 0, 3);
            glBindVertexArray(0);
            glUseProgram(0);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            s = volume.endFrame();
            ++frames;
        } while (!s.converged && !s.starvedOnly && frames < kMaxFrames);
        gv::gl::checkGlError("torus draw loop");
        std::printf("fragment path: %d frames, converged %s, starvedOnly %s, slots used %u, raysOutsideFrame %llu\n",
                    frames, s.converged ? "yes" : "no", s.starvedOnly ? "yes" : "no", s.slotsUsed,
                    static_cast<unsigned long long>(s.raysOutsideFrame));
        if (desc.validateProducers) {
            const gv::ProducerValidation v = volume.producerValidation();
            std::printf("validation: %llu checked, %llu inconsistent\n", (unsigned long long)v.checked,
                        (unsigned long long)v.inconsistent);
            if (v.hasFirst) std::printf("  %s\n", v.first.describe(producer->name()).c_str());
        }
        mine = gv::readTexture(colour);
        glDeleteVertexArrays(1, &vao);
        glDeleteFramebuffers(1, &fbo);
        if (!s.converged) {
            std::fprintf(stderr, "fragment path did not converge\n");
            gv::writePng(prefix + "fragment.png", mine);
            return 1;
        }
    }

    // ---- 2. The reference: the library's compute renderer on a second volume -----------------
    gv::Image reference;
    {
        gv::Volume volume(desc, producer);
        gv::RenderTarget target(kWidth, kHeight);
        gv::RenderOptions ref = options;
        ref.mode = gv::RenderMode::Quality;
        const gv::FrameStats s = volume.renderFrame(camera, target, ref);
        std::printf("compute path: %u rounds, converged %s, %llu bricks\n", s.rounds, s.converged ? "yes" : "no",
                    static_cast<unsigned long long>(s.bricksProduced));
        reference = gv::readTexture(target.color);
        if (!s.converged) std::fprintf(stderr, "warning: reference did not converge\n");
    }

    gv::writePng(prefix + "fragment.png", mine);
    gv::writePng(prefix + "reference.png", reference);

    const gv::ImageDiff lib = gv::compareImages(mine, reference);
    const Diff d = compare(mine, reference);
    size_t covered = 0;
    for (size_t i = 3; i < reference.rgba.size(); i += 4) covered += reference.rgba[i] > 0;
    std::printf("coverage: %zu of %d reference pixels non-transparent\n", covered, kWidth * kHeight);
    std::printf("mean %.5f  max %d  pixels > 8 steps %zu  (gv::compareImages: mean %.5f max %d psnr %.2f differing %zu)\n",
                d.mean, d.max, d.over8, lib.meanAbs, lib.maxAbs, lib.psnr, lib.differingPixels);
    gv::OutlierOptions outlierOptions;
    outlierOptions.threshold = 8;
    const gv::OutlierReport outliers = gv::countOutliers(mine, reference, outlierOptions);
    std::printf("outliers over 8 steps away from edges: %zu of %zu pixels (max deviation %d)\n", outliers.outliers,
                outliers.counted, outliers.maxDeviation);
    const bool pass = lib.sameSize && covered > 0 && d.mean <= 1.0 && d.over8 == 0 && outliers.outliers == 0;
    std::printf("%s\n", pass ? "PASS" : "FAIL");
    return pass ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    std::string prefix = argc > 1 ? argv[1] : "./";
    if (!prefix.empty() && prefix.back() != '/' && prefix.back() != '-' && prefix.back() != '_') prefix += '/';
    std::unique_ptr<gv::gl::Context> context;
    try {
        context = gv::gl::Context::create();  // headless; GV_GL_BACKEND picks the backend
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "%s: %s\n", gv::errorCodeName(e.code()), e.what());
        return e.code() == gv::ErrorCode::NoContext ? 77 : 1;
    }
    std::printf("GL: %s | %s | %s\n", context->info().vendor.c_str(), context->info().renderer.c_str(),
                context->info().version.c_str());
    try {
        return run(prefix);
    } catch (const gv::Error& e) {
        std::fprintf(stderr, "%s: %s\n", gv::errorCodeName(e.code()), e.what());
        return e.code() == gv::ErrorCode::NoContext ? 77 : 1;
    }
}
