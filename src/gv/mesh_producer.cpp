// MeshProducer: packs the scene (instance table + each distinct mesh's BVH once) and drives
// glsl/gv/mesh/mesh_producer.glsl.
#include "gv/mesh_producer.hpp"

#include "gv/volume.hpp"

#include "gv/error.hpp"
#include "gv/gl/objects.hpp"
#include "gv/gl/shader.hpp"
#include "gv/layout.hpp"
#include "gv/mesh_layout.hpp"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace gv {

namespace ml = mesh_layout;

struct MeshProducer::Gpu {
    gl::Buffer buffer;
};

namespace {

// The uniform scale of a rigid + uniform-scale transform, or 0 when it is not one.
float uniformScaleOf(const glm::mat4& m) {
    glm::mat3 linear(m);
    float s = glm::length(linear[0]);
    if (!(s > 0.0f) || !std::isfinite(s)) return 0.0f;
    glm::mat3 rotation = linear / s;
    glm::mat3 residual = glm::transpose(rotation) * rotation - glm::mat3(1.0f);
    float worst = 0.0f;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) worst = std::max(worst, std::abs(residual[c][r]));
    if (worst > 1e-4f || glm::determinant(rotation) <= 0.0f) return 0.0f;
    if (std::abs(m[0][3]) + std::abs(m[1][3]) + std::abs(m[2][3]) > 0.0f || m[3][3] != 1.0f) return 0.0f;
    return s;
}

// The area-weighted mean surface colour, what constant interior nodes show (alpha 1).
glm::vec4 meanSurfaceColour(const Mesh& mesh) {
    glm::dvec3 sum(0.0);
    double area = 0.0;
    for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
        const glm::uvec3& tri = mesh.triangles[t];
        glm::vec3 a = mesh.positions[tri.x], b = mesh.positions[tri.y], c = mesh.positions[tri.z];
        double w = 0.5 * double(glm::length(glm::cross(b - a, c - a)));
        sum += w * glm::dvec3(meshSurfaceColor(mesh, t, glm::vec3(1.0f / 3.0f)));
        area += w;
    }
    glm::vec3 mean = area > 0.0 ? glm::vec3(sum / area) : glm::vec3(mesh.baseColorFactor);
    return glm::vec4(mean, 1.0f);
}

// The SDF mode's stored band R (tree units): the hook's reach plus two voxels of the finest level.
float sdfBand(const MeshProducerDesc& desc, uint32_t maxDepth, uint32_t brickSize, uint32_t branching) {
    float finestVoxel = std::pow(float(branching), -float(maxDepth)) / float(brickSize);
    return desc.surfaceReach + 2.0f * finestVoxel;
}

}  // namespace

MeshProducer::MeshProducer(std::vector<MeshInstance> instances, MeshProducerDesc desc)
    : desc_(desc), instances_(std::move(instances)), sdfRender_(std::make_shared<SdfRender>()) {
    const TreeDesc defaults;
    sdfBand_ = sdfBand(desc_, defaults.maxDepth, defaults.brickSize, defaults.branching);
    if (instances_.empty())
        throw Error(ErrorCode::BadArgument, "MeshProducer: no instances; give at least one MeshInstance with a MeshBvh");
    const bool sharpened = desc_.sharpenCoverage;
    if (!desc_.rampOffset) desc_.rampOffset = sharpened ? 1.0f : 0.1f;
    if (!desc_.rampWidth) desc_.rampWidth = sharpened ? 2.0f : 1.0f;
    if (!(*desc_.rampWidth > 0.0f) || !std::isfinite(*desc_.rampOffset) || !std::isfinite(*desc_.rampWidth))
        throw Error(ErrorCode::BadArgument, "MeshProducerDesc: rampWidth must be > 0 (voxels) and rampOffset finite");
    if (desc_.mode == MeshVoxelization::SignedDistance && !(desc_.surfaceReach >= 0.0f))
        throw Error(ErrorCode::BadArgument, "MeshProducerDesc::surfaceReach must be >= 0 (tree units)");
    std::map<const MeshBvh*, uint32_t> blockOf;
    std::vector<std::vector<uint32_t>> blocks;
    words_.assign(ml::GV_MESH_SCENE_HEADER_WORDS + instances_.size() * ml::GV_MESH_INSTANCE_WORDS, 0u);
    for (size_t i = 0; i < instances_.size(); ++i) {
        const MeshInstance& inst = instances_[i];
        if (!inst.bvh)
            throw Error(ErrorCode::BadArgument, "MeshProducer: instance " + std::to_string(i) + " has no MeshBvh (MeshInstance::bvh)");
        if (uniformScaleOf(inst.transform) == 0.0f)
            throw Error(ErrorCode::BadArgument, "MeshProducer: instance " + std::to_string(i) + " ('" + inst.bvh->mesh().source +
                                                    "'): MeshInstance::transform must be a rotation, a positive uniform scale and a "
                                                    "translation (distances are scaled once, no shear or mirror)");
        if (blockOf.count(inst.bvh.get()) == 0) {
            blockOf[inst.bvh.get()] = uint32_t(words_.size());
            std::vector<uint32_t> packed = inst.bvh->packGpu();
            words_.insert(words_.end(), packed.begin(), packed.end());
        }
        meshOffsets_.push_back(blockOf[inst.bvh.get()]);
    }
    words_[ml::GV_MESH_SCENE_INSTANCE_COUNT] = uint32_t(instances_.size());
    for (size_t i = 0; i < instances_.size(); ++i) writeInstance(i);
}

MeshProducer::~MeshProducer() = default;

void MeshProducer::writeInstance(size_t i) {
    const MeshInstance& inst = instances_[i];
    const size_t at = ml::GV_MESH_SCENE_HEADER_WORDS + i * ml::GV_MESH_INSTANCE_WORDS;
    auto putFloat = [&](size_t w, float v) { std::memcpy(&words_[w], &v, 4); };
    words_[at + ml::GV_MESH_INSTANCE_MESH] = meshOffsets_[i];
    putFloat(at + ml::GV_MESH_INSTANCE_SCALE, uniformScaleOf(inst.transform));
    MeshBounds box = instanceBox(i);
    for (int k = 0; k < 3; ++k) {
        putFloat(at + ml::GV_MESH_INSTANCE_BOX_MIN + k, box.min[k]);
        putFloat(at + ml::GV_MESH_INSTANCE_BOX_MAX + k, box.max[k]);
    }
    glm::mat4 treeToMesh = glm::inverse(inst.transform);
    for (int row = 0; row < 3; ++row)
        for (int column = 0; column < 4; ++column)
            putFloat(at + ml::GV_MESH_INSTANCE_TREE_TO_MESH + 4 * row + column, treeToMesh[column][row]);
    glm::vec4 interior = meanSurfaceColour(inst.bvh->mesh());
    for (int k = 0; k < 4; ++k) putFloat(at + ml::GV_MESH_INSTANCE_INTERIOR_COLOR + k, interior[k]);
    tableDirty_ = true;
}

MeshBounds MeshProducer::instanceBox(size_t i) const {
    const MeshInstance& inst = instances_.at(i);
    MeshBounds local = inst.bvh->bounds();
    MeshBounds box{glm::vec3(INFINITY), glm::vec3(-INFINITY)};
    for (int k = 0; k < 8; ++k) {
        glm::vec3 corner((k & 1) ? local.max.x : local.min.x, (k & 2) ? local.max.y : local.min.y, (k & 4) ? local.max.z : local.min.z);
        glm::vec3 p = glm::vec3(inst.transform * glm::vec4(corner, 1.0f));
        box.min = glm::min(box.min, p);
        box.max = glm::max(box.max, p);
    }
    return box;
}

std::array<MeshBounds, 2> MeshProducer::setInstanceTransform(size_t i, const glm::mat4& transform) {
    if (i >= instances_.size())
        throw Error(ErrorCode::BadArgument, "MeshProducer::setInstanceTransform: instance " + std::to_string(i) + " of " +
                                                std::to_string(instances_.size()));
    if (uniformScaleOf(transform) == 0.0f)
        throw Error(ErrorCode::BadArgument, "MeshProducer::setInstanceTransform: the transform of instance " + std::to_string(i) +
                                                " must be a rotation, a positive uniform scale and a translation");
    MeshBounds before = instanceBox(i);
    instances_[i].transform = transform;
    writeInstance(i);
    return {before, instanceBox(i)};
}

std::string MeshProducer::glsl() const {
    std::string text = desc_.mode == MeshVoxelization::SignedDistance ? "#define GV_MESH_SDF 1\n" : "";
    return text + "#include \"gv/mesh/mesh_producer.glsl\"\n";
}

void MeshProducer::setUniforms(const gl::Program& program) const {
    if (!gpu_) {
        gpu_ = std::make_unique<Gpu>();
        gpu_->buffer = gl::Buffer({words_.size() * 4, gl::BufferMapping::None, false, words_.data(), true, "mesh-scene"});
        tableDirty_ = false;
    } else if (tableDirty_) {
        // The instance table only (the counters and meshes are the GPU's / unchanged).
        size_t from = ml::GV_MESH_SCENE_HEADER_WORDS, count = instances_.size() * ml::GV_MESH_INSTANCE_WORDS;
        gpu_->buffer.upload(from * 4, count * 4, words_.data() + from);
        tableDirty_ = false;
    }
    gpu_->buffer.bindBase(GL_SHADER_STORAGE_BUFFER, layout::GV_BINDING_MESH);
    glUniform1f(program.uniform("u_mesh_ramp_offset"), *desc_.rampOffset);
    glUniform1f(program.uniform("u_mesh_ramp_width"), *desc_.rampWidth);
    glUniform1f(program.uniform("u_mesh_winding_beta"), desc_.windingBeta);
    glUniform1i(program.uniform("u_mesh_exact_rule"), desc_.exactEmptyRule ? 1 : 0);
    glUniform1f(program.uniform("u_mesh_surface_reach"), desc_.surfaceReach);
    glUniform1f(program.uniform("u_mesh_sdf_band"), sdfBand_);
    glUniform1f(program.uniform("u_mesh_band_voxels"), kBandVoxels);
    glUniform1f(program.uniform("u_mesh_data_reach_voxels"), kDataReachVoxels);
    glUniform1f(program.uniform("u_mesh_empty_reach_voxels"), emptyReachVoxels());
}

float MeshProducer::emptyReachVoxels() const {
    const float rounding = 0.05f;
    // The parent's voxels are `branching` of the node's.
    const float n = float(branching_);
    if (desc_.mode == MeshVoxelization::SignedDistance) return n * (1.0f + std::sqrt(3.0f)) + rounding;
    return n * (1.0f + std::max(*desc_.rampOffset, 0.0f)) + rounding;
}

float MeshProducer::invalidationMargin() const {
    return desc_.mode == MeshVoxelization::SignedDistance ? desc_.surfaceReach + sdfBand_ : 0.0f;
}

InvalidationStats MeshProducer::invalidate(Volume& volume, const MeshBounds& box) const {
    const glm::vec3 margin(invalidationMargin());
    return volume.invalidate(box.min - margin, box.max + margin, invalidationReachVoxels());
}

TreeDesc MeshProducer::treeDesc(TreeDesc base) const {
    if (desc_.mode == MeshVoxelization::SignedDistance) {
        base.channels = {{ChannelFormat::R16F, "distance"}, {ChannelFormat::RGBA8, "normal"}, {ChannelFormat::RGBA8, "color"}};
        base.brickOccupancy = false;  // zero is no "empty" for a stored distance
    } else {
        base.channels = {{ChannelFormat::RGBA8, "color"}, {ChannelFormat::RGBA8, "normal"}};
    }
    sdfBand_ = sdfBand(desc_, base.maxDepth, base.brickSize, base.branching);
    branching_ = base.branching;
    return base;
}

ShadingDesc MeshProducer::shadingDesc() const {
    ShadingDesc shading;
    shading.normals = NormalSource::Stored;
    std::shared_ptr<SdfRender> render = sdfRender_;
    if (desc_.mode == MeshVoxelization::Coverage) {
        if (!desc_.sharpenCoverage) return shading;
        shading.hookGlsl = "#include \"gv/mesh/coverage_shading.glsl\"\n";
        shading.hookShades = true;
        shading.linearLevelBlend = true;
        const float storedOffset = *desc_.rampOffset, storedWidth = *desc_.rampWidth;
        shading.setHookUniforms = [render, storedOffset, storedWidth](const gl::Program& program) {
            glUniform1f(program.uniform("u_cov_stored_offset"), storedOffset);
            glUniform1f(program.uniform("u_cov_stored_width"), storedWidth);
            glUniform1f(program.uniform("u_cov_offset"), render->rampOffset);
            glUniform1f(program.uniform("u_cov_width"), std::max(render->rampWidth, 1e-3f));
        };
        return shading;
    }
    shading.hookGlsl = "#define GV_SDF_COLOR_CHANNEL 2\n#include \"gv/mesh/sdf_shading.glsl\"\n";
    shading.hookShades = true;
    const float band = sdfBand_;
    shading.setHookUniforms = [render, band](const gl::Program& program) {
        glUniform1f(program.uniform("u_sdf_scale"), 1.0f);
        glUniform1f(program.uniform("u_sdf_offset"), band);
        glUniform1f(program.uniform("u_sdf_iso"), render->iso);
        glUniform1f(program.uniform("u_sdf_ramp_offset"), std::min(render->rampOffset, 0.0f));
        glUniform1f(program.uniform("u_sdf_ramp_width"), std::max(render->rampWidth, 1e-3f));
        glUniform4f(program.uniform("u_sdf_color"), 1.0f, 1.0f, 1.0f, 1.0f);
        glUniform1i(program.uniform("u_sdf_amplify"), render->amplify);
        glUniform1f(program.uniform("u_sdf_amplitude"), render->amplitude);
        glUniform1f(program.uniform("u_sdf_frequency"), render->frequency);
        glUniform1i(program.uniform("u_sdf_octaves"), render->octaves);
        glUniform1f(program.uniform("u_sdf_volume_depth"), render->volumeDepth);
    };
    return shading;
}

std::vector<MeshOracleCounts> MeshProducer::oracleCountsByLevel() const {
    std::vector<MeshOracleCounts> levels;
    if (!gpu_) return levels;
    uint32_t counters[3 * ml::GV_MESH_COUNTER_LEVELS];
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    gpu_->buffer.download(ml::GV_MESH_SCENE_COUNTERS * 4, sizeof counters, counters);
    for (uint32_t level = 0; level < ml::GV_MESH_COUNTER_LEVELS; ++level) {
        MeshOracleCounts c{counters[3 * level + layout::GV_ANSWER_EMPTY], counters[3 * level + layout::GV_ANSWER_CONSTANT],
                           counters[3 * level + layout::GV_ANSWER_DATA]};
        levels.push_back(c);
    }
    while (!levels.empty() && levels.back().total() == 0) levels.pop_back();
    return levels;
}

void MeshProducer::resetOracleCounts() const {
    if (!gpu_) return;
    const uint32_t zeros[3 * ml::GV_MESH_COUNTER_LEVELS] = {};
    gpu_->buffer.upload(ml::GV_MESH_SCENE_COUNTERS * 4, sizeof zeros, zeros);
}

}  // namespace gv
