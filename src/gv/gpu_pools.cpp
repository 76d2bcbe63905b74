#include "gv/gpu_pools.hpp"

#include "gv/error.hpp"

#include <algorithm>
#include <string>

namespace gv {

using namespace layout;

namespace {

GLenum atlasFormat(ChannelFormat f) {
    return f == ChannelFormat::RGBA8 ? GL_RGBA8 : f == ChannelFormat::R16F ? GL_R16F : GL_R32F;
}

} // namespace

gl::Buffer makeMappedBuffer(size_t bytes, bool cpuReads, const char* label) {
    return gl::Buffer({bytes, gl::BufferMapping::Coherent, cpuReads, nullptr, true, label});
}

namespace {

PoolSizes sizesOf(const TreeLayout& layout) {
    PoolSizes sizes;
    sizes.tileCount = layout.tileCount;
    sizes.nodesPerTile = layout.nodesPerTile;
    sizes.brickCount = layout.brickCount;
    sizes.brickPoolWords = layout.storage == BrickStorage::Buffer ? layout.brickPoolWords : 0;
    sizes.requestCapacity = layout.desc.requestCapacity;
    sizes.frameBlockBytes = sizeof(FrameUniforms);
    return sizes;
}

} // namespace

GpuPools::GpuPools(const TreeLayout& layout, bool mapped) : layout_(layout), sizes_(sizesOf(layout)), mapped_(mapped) {
    allocate(layout_.storage == BrickStorage::Atlas);
}

GpuPools::GpuPools(const PoolSizes& sizes, bool mapped) : sizes_(sizes), mapped_(mapped) { allocate(false); }

void GpuPools::allocate(bool atlas) {
    // Every SSBO must fit the driver's block size (llvmpipe: 128 MiB), or shaders read past it.
    GLint64 maxBlock = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
    auto checkBlock = [&](const char* what, uint64_t bytes, const char* fix) {
        if (maxBlock > 0 && bytes > uint64_t(maxBlock))
            throw Error(ErrorCode::OutOfMemory, std::string(sizes_.owner) + ": the " + what + " needs " +
                                                    std::to_string(bytes >> 20) +
                                                    " MiB, above this driver's GL_MAX_SHADER_STORAGE_BLOCK_SIZE of " +
                                                    std::to_string(maxBlock >> 20) + " MiB; " + fix);
    };
    const uint64_t nodeCount = uint64_t(sizes_.tileCount) * sizes_.nodesPerTile;
    checkBlock("node pool", nodeCount * GV_NODE_WORDS * 4, sizes_.fixNodes);
    checkBlock("request stamps", nodeCount * 8, sizes_.fixNodes);
    if (!atlas) checkBlock("brick pool", sizes_.brickPoolWords * 4, sizes_.fixBricks);

    const bool mapped = mapped_;
    const gl::BufferMapping poolMapping = mapped ? gl::BufferMapping::Coherent : gl::BufferMapping::None;
    // Mapped: the CPU read-modify-writes node words (gv/node_words.glsl), so the mapping must
    // allow reads.
    nodes_ = gl::Buffer({size_t(nodeCount) * GV_NODE_WORDS * 4, poolMapping, mapped, nullptr, true, "gv-nodes"});
    if (atlas) {
        // The brick SSBO stays bound (a tiny placeholder) so user shaders built for either
        // storage find their bindings; the bricks live in one 3D texture per channel.
        bricks_ = gl::Buffer({16, gl::BufferMapping::None, false, nullptr, true, "gv-bricks-unused"});
        const int s = int(layout_.brickSide);
        for (uint32_t c = 0; c < layout_.channelCount; ++c)
            atlas_[c] = gl::Texture({GL_TEXTURE_3D, atlasFormat(layout_.desc.channels[c].format),
                                     s * int(layout_.atlasBricks[0]), s * int(layout_.atlasBricks[1]),
                                     s * int(layout_.atlasBricks[2]), 1, GL_LINEAR, "gv-atlas"});
    } else {
        bricks_ = gl::Buffer({size_t(sizes_.brickPoolWords) * 4, poolMapping, false, nullptr, true, "gv-bricks"});
        if (!mapped) bricks_.clearToZero();
    }
    if (!mapped) nodes_.clearToZero();
    if (layout_.occupancy) {
        // All bits set until occupancy.comp has looked at a slot: "may hold something" is never
        // wrong, only slower.
        occupancy_ = gl::Buffer({size_t(sizes_.brickCount) * GV_OCCUPANCY_WORDS * 4, gl::BufferMapping::None, false, nullptr,
                                 true, "gv-occupancy"});
        const GLuint allSet = 0xFFFFFFFFu;
        glClearNamedBufferData(occupancy_.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &allSet);
    }
    const size_t usageBytes = size_t(sizes_.tileCount + sizes_.brickCount) * 4;
    const size_t requestBytes = (GV_REQUEST_HEADER_WORDS + size_t(sizes_.requestCapacity) * GV_REQUEST_ENTRY_WORDS) * 4;
    if (mapped) {
        usage_ = makeMappedBuffer(usageBytes, true, "gv-usage");
        requests_ = makeMappedBuffer(requestBytes, true, "gv-requests");
    } else {
        usage_ = gl::Buffer({usageBytes, gl::BufferMapping::None, false, nullptr, true, "gv-usage"});
        usage_.clearToZero();
        requests_ = gl::Buffer({requestBytes, gl::BufferMapping::None, false, nullptr, true, "gv-requests"});
        usageReadback_ = makeMappedBuffer(usageBytes, true, "gv-usage-readback");
        requestsReadback_ = makeMappedBuffer(requestBytes, true, "gv-requests-readback");
    }
    requestStamps_ = gl::Buffer({size_t(nodeCount) * 2 * 4, gl::BufferMapping::None, false, nullptr, true, "gv-request-stamps"});
    requestStamps_.clearToZero();
    GLint alignment = 256;
    glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &alignment);
    const size_t a = size_t(std::max(alignment, 1));
    frameBlockStride_ = (sizes_.frameBlockBytes + a - 1) / a * a;
    frameUbo_ = makeMappedBuffer(frameBlockStride_ * kFrameBlockSlots, false, "gv-frame");
}

void GpuPools::bindFrameBlock(uint32_t slot) const {
    glBindBufferRange(GL_UNIFORM_BUFFER, GV_BINDING_FRAME_UBO, frameUbo_.id(), GLintptr(slot * frameBlockStride_),
                      GLsizeiptr(sizes_.frameBlockBytes));
}

void GpuPools::bind() const {
    nodes_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_NODES);
    usage_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_USAGE);
    requests_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_REQUESTS);
    requestStamps_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_REQUEST_STAMPS);
    bricks_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_BRICKS);
    if (occupancy_.id()) occupancy_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_OCCUPANCY);
    for (uint32_t c = 0; c < layout_.channelCount; ++c)
        if (atlas_[c].id()) atlas_[c].bindUnit(GV_TEXTURE_ATLAS + c);
    bindFrameBlock(0);
}

void GpuPools::bindAtlasImages() const {
    for (uint32_t c = 0; c < layout_.channelCount; ++c)
        if (atlas_[c].id()) atlas_[c].bindImage(GV_IMAGE_ATLAS + c, GL_WRITE_ONLY);
}

void GpuPools::copyFeedbackForCpu(uint32_t tileEnd, uint32_t slotEnd) const {
    if (!usageReadback_.id()) return;
    // Only the allocated ranges: stamps of never-allocated tiles and slots are never read.
    glCopyNamedBufferSubData(usage_.id(), usageReadback_.id(), 0, 0, GLsizeiptr(tileEnd) * 4);
    const GLintptr slots = GLintptr(sizes_.tileCount) * 4;
    glCopyNamedBufferSubData(usage_.id(), usageReadback_.id(), slots, slots, GLsizeiptr(slotEnd) * 4);
    glCopyNamedBufferSubData(requests_.id(), requestsReadback_.id(), 0, 0, GLsizeiptr(requests_.size()));
    glMemoryBarrier(GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
}

std::vector<uint32_t> GpuPools::readBrick(uint32_t slot, uint32_t channel) const {
    const ChannelFormat format = layout_.desc.channels.at(channel).format;
    std::vector<uint32_t> words(layout_.wordsPerBrick[channel], 0u);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
    if (layout_.storage == BrickStorage::Buffer) {
        bricks_.download((layout_.channelOffset[channel] + size_t(slot) * words.size()) * 4, words.size() * 4, words.data());
        return words;
    }
    const uint32_t s = layout_.brickSide, v = layout_.voxelsPerBrick;
    const uint32_t bx = slot % layout_.atlasBricks[0], by = (slot / layout_.atlasBricks[0]) % layout_.atlasBricks[1],
                   bz = slot / (layout_.atlasBricks[0] * layout_.atlasBricks[1]);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (format == ChannelFormat::R16F) {
        std::vector<uint16_t> halves(v);
        glGetTextureSubImage(atlas_[channel].id(), 0, GLint(bx * s), GLint(by * s), GLint(bz * s), GLsizei(s), GLsizei(s),
                             GLsizei(s), GL_RED, GL_HALF_FLOAT, GLsizei(v * 2), halves.data());
        for (uint32_t i = 0; i < v; ++i) words[i >> 1] |= uint32_t(halves[i]) << ((i & 1u) * 16);
    } else {
        glGetTextureSubImage(atlas_[channel].id(), 0, GLint(bx * s), GLint(by * s), GLint(bz * s), GLsizei(s), GLsizei(s),
                             GLsizei(s), format == ChannelFormat::RGBA8 ? GL_RGBA : GL_RED,
                             format == ChannelFormat::RGBA8 ? GL_UNSIGNED_BYTE : GL_FLOAT, GLsizei(v * 4), words.data());
    }
    gl::checkGlError("Volume::readBrick");
    return words;
}

std::vector<uint32_t> GpuPools::readNodes() const {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<uint32_t> words(size_t(sizes_.nodeCount()) * GV_NODE_WORDS);
    nodes_.download(0, words.size() * 4, words.data());
    return words;
}

std::vector<uint32_t> GpuPools::readRequestStamps() const {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<uint32_t> words(size_t(sizes_.nodeCount()) * 2);
    requestStamps_.download(0, words.size() * 4, words.data());
    return words;
}

} // namespace gv
