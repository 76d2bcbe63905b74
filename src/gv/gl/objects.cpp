#include "gv/gl/objects.hpp"

#include "gv/error.hpp"

#include <cstring>

namespace gv::gl {

void checkGlError(const char* what) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    char code[16];
    std::snprintf(code, sizeof code, "0x%04X", e);
    const char* name = e == GL_OUT_OF_MEMORY         ? " (GL_OUT_OF_MEMORY)"
                       : e == GL_INVALID_OPERATION   ? " (GL_INVALID_OPERATION)"
                       : e == GL_INVALID_VALUE       ? " (GL_INVALID_VALUE)"
                       : e == GL_INVALID_ENUM        ? " (GL_INVALID_ENUM)"
                                                     : "";
    throw Error(e == GL_OUT_OF_MEMORY ? ErrorCode::OutOfMemory : ErrorCode::GlError,
                std::string(what) + ": GL error " + code + name);
}

// [SECTION] Buffer
Buffer::Buffer(const BufferDesc& desc) : bytes_(desc.bytes), mapping_(desc.mapping) {
    if (desc.bytes == 0) throw Error(ErrorCode::BadArgument, "BufferDesc::bytes is 0; give the size in bytes");
    while (glGetError() != GL_NO_ERROR) {}
    glCreateBuffers(1, &id_);
    GLbitfield flags = 0;
    GLbitfield mapFlags = 0;
    switch (desc.mapping) {
    case BufferMapping::None: flags = desc.dynamicUpload ? GL_DYNAMIC_STORAGE_BIT : 0; break;
    case BufferMapping::Coherent:
        flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
        mapFlags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
        break;
    case BufferMapping::ExplicitFlush:
        flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT;
        mapFlags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_FLUSH_EXPLICIT_BIT;
        break;
    }
    if (desc.mapping != BufferMapping::None && desc.cpuReads) {
        flags |= GL_MAP_READ_BIT;
        mapFlags |= GL_MAP_READ_BIT;
        // Reads through a non-coherent mapping would need glMemoryBarrier(CLIENT_MAPPED) plus
        // a fence anyway; coherent keeps the request/usage readback simple.
        if (desc.mapping == BufferMapping::ExplicitFlush) {
            flags |= GL_MAP_COHERENT_BIT;
            mapFlags |= GL_MAP_COHERENT_BIT;
        }
    }
    glNamedBufferStorage(id_, GLsizeiptr(desc.bytes), desc.initialData, flags);
    if (desc.label) glObjectLabel(GL_BUFFER, id_, -1, desc.label);
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        glDeleteBuffers(1, &id_);
        id_ = 0;
        throw Error(e == GL_OUT_OF_MEMORY ? ErrorCode::OutOfMemory : ErrorCode::GlError,
                    std::string("buffer '") + (desc.label ? desc.label : "unnamed") + "' of " +
                        std::to_string(desc.bytes) + " bytes could not be created (GL error " +
                        std::to_string(e) + "); lower the pool sizes");
    }
    if (mapFlags) {
        mapped_ = glMapNamedBufferRange(id_, 0, GLsizeiptr(desc.bytes), mapFlags);
        if (!mapped_) {
            glDeleteBuffers(1, &id_);
            id_ = 0;
            throw Error(ErrorCode::GlError, std::string("buffer '") + (desc.label ? desc.label : "unnamed") +
                                                "' could not be persistently mapped");
        }
        if (!desc.initialData && desc.mapping != BufferMapping::None) std::memset(mapped_, 0, desc.bytes);
        if (desc.mapping == BufferMapping::ExplicitFlush) flush(0, desc.bytes);
    }
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
    if (id_) {
        if (mapped_) glUnmapNamedBuffer(id_);
        glDeleteBuffers(1, &id_);
    }
    id_ = 0;
    mapped_ = nullptr;
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        release();
        id_ = std::exchange(o.id_, 0);
        bytes_ = std::exchange(o.bytes_, 0);
        mapping_ = o.mapping_;
        mapped_ = std::exchange(o.mapped_, nullptr);
    }
    return *this;
}

void Buffer::flush(size_t offset, size_t bytes) const {
    if (mapping_ == BufferMapping::ExplicitFlush && bytes > 0)
        glFlushMappedNamedBufferRange(id_, GLintptr(offset), GLsizeiptr(bytes));
}

void Buffer::upload(size_t offset, size_t bytes, const void* data) const {
    if (mapped_) {
        std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
        flush(offset, bytes);
    } else {
        glNamedBufferSubData(id_, GLintptr(offset), GLsizeiptr(bytes), data);
    }
}

void Buffer::download(size_t offset, size_t bytes, void* out) const {
    glGetNamedBufferSubData(id_, GLintptr(offset), GLsizeiptr(bytes), out);
}

void Buffer::clearToZero() const {
    const uint32_t zero = 0;
    glClearNamedBufferData(id_, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

// [SECTION] Texture
Texture::Texture(const TextureDesc& desc) : desc_(desc) {
    glCreateTextures(desc.target, 1, &id_);
    if (desc.target == GL_TEXTURE_3D || desc.target == GL_TEXTURE_2D_ARRAY)
        glTextureStorage3D(id_, desc.levels, desc.format, desc.width, desc.height, desc.depth);
    else
        glTextureStorage2D(id_, desc.levels, desc.format, desc.width, desc.height);
    glTextureParameteri(id_, GL_TEXTURE_MIN_FILTER, GLint(desc.filter));
    glTextureParameteri(id_, GL_TEXTURE_MAG_FILTER, GLint(desc.filter));
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(id_, wrap, GL_CLAMP_TO_EDGE);
    if (desc.label) glObjectLabel(GL_TEXTURE, id_, -1, desc.label);
    checkGlError(desc.label ? desc.label : "texture creation");
}

Texture::~Texture() { release(); }

void Texture::release() {
    if (id_) glDeleteTextures(1, &id_);
    id_ = 0;
}

Texture& Texture::operator=(Texture&& o) noexcept {
    if (this != &o) {
        release();
        id_ = std::exchange(o.id_, 0);
        desc_ = o.desc_;
    }
    return *this;
}

void Texture::bindImage(GLuint unit, GLenum access, int level) const {
    const bool layered = desc_.target == GL_TEXTURE_3D || desc_.target == GL_TEXTURE_2D_ARRAY;
    glBindImageTexture(unit, id_, level, layered ? GL_TRUE : GL_FALSE, 0, access,
                       desc_.format);
}

// [SECTION] Program
Program::~Program() { release(); }

void Program::release() {
    if (id_) glDeleteProgram(id_);
    id_ = 0;
}

Program& Program::operator=(Program&& o) noexcept {
    if (this != &o) {
        release();
        id_ = std::exchange(o.id_, 0);
    }
    return *this;
}

// [SECTION] Fence
Fence::~Fence() { release(); }

void Fence::release() {
    if (sync_) glDeleteSync(sync_);
    sync_ = nullptr;
}

Fence& Fence::operator=(Fence&& o) noexcept {
    if (this != &o) {
        release();
        sync_ = std::exchange(o.sync_, nullptr);
    }
    return *this;
}

void Fence::insert() {
    if (sync_) glDeleteSync(sync_);
    sync_ = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
}

bool Fence::wait(uint64_t timeoutNs) {
    if (!sync_) return true;
    const GLenum r = glClientWaitSync(sync_, GL_SYNC_FLUSH_COMMANDS_BIT, timeoutNs);
    if (r == GL_WAIT_FAILED) throw Error(ErrorCode::GlError, "glClientWaitSync failed");
    if (r == GL_TIMEOUT_EXPIRED) return false;
    glDeleteSync(sync_);
    sync_ = nullptr;
    return true;
}

} // namespace gv::gl
