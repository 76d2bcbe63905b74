// Volume::query: batches of spatial queries (gv/query.comp, gv/query.glsl) through the same lazy
// cache as rays. Apart from volume.cpp because it is a use of the frame protocol, not part of it.
#include "gv/volume.hpp"
#include "gv/error.hpp"
#include <string>

namespace gv {

using namespace layout;

namespace {

size_t bufferBytes(GLuint buffer) {
    GLint64 bytes = 0;
    glGetNamedBufferParameteri64v(buffer, GL_BUFFER_SIZE, &bytes);
    return size_t(bytes);
}

// A batch's buffer: an existing GL buffer of at least `needed` bytes, or an error naming the field.
void checkBuffer(GLuint buffer, size_t needed, const char* field) {
    const std::string name = std::string("Volume::query: QueryBatch::") + field;
    if (buffer == 0 || !glIsBuffer(buffer))
        throw Error(ErrorCode::BadArgument, name + " is not a GL buffer (0 or a deleted name): give the id of a buffer of " +
                                                std::to_string(needed) + " bytes");
    const size_t bytes = bufferBytes(buffer);
    if (bytes < needed)
        throw Error(ErrorCode::BadArgument, name + " holds " + std::to_string(bytes) + " bytes; the batch needs " +
                                                std::to_string(needed) + " (make it larger or the batch smaller)");
}

}  // namespace

QueryCounts Volume::query(const QueryBatch& batch) {
    const uint32_t kind = uint32_t(batch.kind);
    if (kind > uint32_t(QueryKind::FirstHit))
        throw Error(ErrorCode::BadArgument, "Volume::query: QueryBatch::kind " + std::to_string(kind) +
                                                " is not a gv::QueryKind (Value, Region, Occupancy or FirstHit)");
    if ((batch.kind == QueryKind::Value || batch.kind == QueryKind::Region) && batch.channel >= layout_.channelCount)
        throw Error(ErrorCode::BadArgument, "Volume::query: QueryBatch::channel " + std::to_string(batch.channel) +
                                                " does not exist: the tree has " + std::to_string(layout_.channelCount) +
                                                " channel(s)");
    QueryCounts counts;
    if (batch.count == 0) return counts;
    const size_t inputs = batch.kind == QueryKind::FirstHit ? 2 : 1;
    checkBuffer(batch.input, size_t(batch.count) * inputs * 16, "input");
    checkBuffer(batch.answers, size_t(batch.count) * 16, "answers");
    if (batch.levels != 0) checkBuffer(batch.levels, size_t(batch.count) * 4, "levels");

    if (!queryProgram_) {
        queryProgram_ = &programs_.compute("gv/query.comp", glslDefines());
        queryCounts_ = gl::Buffer({2 * sizeof(uint32_t), gl::BufferMapping::None, false, nullptr, true, "gv-query-counts"});
    }
    // Outside a frame the batch is a round of its own: beginFrame and endFrame around it, with the
    // last camera (queries name their levels: the camera decides nothing here).
    const bool ownRound = !externalFrameOpen_;
    if (ownRound) beginFrame(haveLastCamera_ ? lastCamera_ : Camera{}, 1, 1);
    else bindPools();
    queryCounts_.clearToZero();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_QUERY_INPUT, batch.input);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_QUERY_ANSWERS, batch.answers);
    // Without a levels buffer the shader writes none; a block is bound anyway (the counters).
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_QUERY_LEVELS, batch.levels ? batch.levels : queryCounts_.id());
    queryCounts_.bindBase(GL_SHADER_STORAGE_BUFFER, GV_BINDING_QUERY_COUNTS);
    queryProgram_->use();
    glUniform1ui(queryProgram_->uniform("u_kind"), kind);
    glUniform1ui(queryProgram_->uniform("u_count"), batch.count);
    glUniform1ui(queryProgram_->uniform("u_channel"), batch.channel);
    glUniform1ui(queryProgram_->uniform("u_ask"), batch.ask ? 1u : 0u);
    glUniform1ui(queryProgram_->uniform("u_write_levels"), batch.levels ? 1u : 0u);
    if (!queryTimer_) glGenQueries(1, &queryTimer_);
    glBeginQuery(GL_TIME_ELAPSED, queryTimer_);
    glDispatchCompute((batch.count + 63) / 64, 1, 1);
    glEndQuery(GL_TIME_ELAPSED);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT);
    uint32_t words[2] = {0, 0};
    queryCounts_.download(0, sizeof words, words);  // waits for the pass
    counts.exact = words[0];
    counts.coarser = words[1];
    GLuint64 ns = 0;
    glGetQueryObjectui64v(queryTimer_, GL_QUERY_RESULT, &ns);
    counts.gpuMs = double(ns) * 1e-6;
    gl::checkGlError("Volume::query");

    if (ownRound) counts.round = endFrame();
    return counts;
}

}  // namespace gv
