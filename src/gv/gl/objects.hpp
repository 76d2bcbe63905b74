// RAII wrappers for the GL objects the library uses: buffers (plain, persistently mapped
// coherent, persistently mapped with explicit flush), textures, programs and fences.
// All objects are move-only and use direct state access (GL 4.5).
#pragma once

#include "gv/gl/gl.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

namespace gv::gl {

// Throws gv::Error(GlError) naming `what` if glGetError reports an error.
void checkGlError(const char* what);

// [SECTION] Buffer
enum class BufferMapping {
    None,           // device-local storage; reached with upload()/download() or by shaders
    Coherent,       // persistent + coherent: CPU writes are seen by the GPU without a flush
    ExplicitFlush,  // persistent, non-coherent writes: call flush() on the written range
};

struct BufferDesc {
    size_t bytes = 0;
    BufferMapping mapping = BufferMapping::None;
    bool cpuReads = false;        // mapped buffers: also map for reading (GPU → CPU traffic)
    const void* initialData = nullptr;
    bool dynamicUpload = true;    // None only: allow upload() after creation
    const char* label = nullptr;  // shown by GL debuggers / KHR_debug messages
};

class Buffer {
public:
    Buffer() = default;
    explicit Buffer(const BufferDesc& desc);
    ~Buffer();
    Buffer(Buffer&& o) noexcept { *this = std::move(o); }
    Buffer& operator=(Buffer&& o) noexcept;

    GLuint id() const { return id_; }
    size_t size() const { return bytes_; }
    BufferMapping mapping() const { return mapping_; }
    // The persistent mapping; nullptr for BufferMapping::None.
    void* mapped() const { return mapped_; }
    template <class T> T* mappedAs() const { return static_cast<T*>(mapped_); }

    void flush(size_t offset, size_t bytes) const;  // ExplicitFlush only
    void upload(size_t offset, size_t bytes, const void* data) const;
    void download(size_t offset, size_t bytes, void* out) const;
    void clearToZero() const;
    void bindBase(GLenum target, GLuint index) const { glBindBufferBase(target, index, id_); }

private:
    void release();
    GLuint id_ = 0;
    size_t bytes_ = 0;
    BufferMapping mapping_ = BufferMapping::None;
    void* mapped_ = nullptr;
};

// [SECTION] Texture
struct TextureDesc {
    GLenum target = GL_TEXTURE_2D;   // GL_TEXTURE_2D, GL_TEXTURE_3D or GL_TEXTURE_2D_ARRAY (depth = layers)
    GLenum format = GL_RGBA8;        // sized internal format
    int width = 1, height = 1, depth = 1;
    int levels = 1;
    GLenum filter = GL_NEAREST;
    const char* label = nullptr;
};

class Texture {
public:
    Texture() = default;
    explicit Texture(const TextureDesc& desc);
    ~Texture();
    Texture(Texture&& o) noexcept { *this = std::move(o); }
    Texture& operator=(Texture&& o) noexcept;

    GLuint id() const { return id_; }
    const TextureDesc& desc() const { return desc_; }
    int width() const { return desc_.width; }
    int height() const { return desc_.height; }
    void bindImage(GLuint unit, GLenum access, int level = 0) const;
    void bindUnit(GLuint unit) const { glBindTextureUnit(unit, id_); }

private:
    void release();
    GLuint id_ = 0;
    TextureDesc desc_;
};

// [SECTION] Program
class Program {
public:
    Program() = default;
    // Takes ownership of a linked program name.
    explicit Program(GLuint id) : id_(id) {}
    ~Program();
    Program(Program&& o) noexcept { *this = std::move(o); }
    Program& operator=(Program&& o) noexcept;

    GLuint id() const { return id_; }
    void use() const { glUseProgram(id_); }
    GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }
    // Local size of a compute program (from the linked binary).
    void workGroupSize(GLint out[3]) const { glGetProgramiv(id_, GL_COMPUTE_WORK_GROUP_SIZE, out); }

private:
    void release();
    GLuint id_ = 0;
};

// [SECTION] Fence
class Fence {
public:
    Fence() = default;
    ~Fence();
    Fence(Fence&& o) noexcept { *this = std::move(o); }
    Fence& operator=(Fence&& o) noexcept;

    void insert();  // replaces a pending fence
    bool pending() const { return sync_ != nullptr; }
    // Waits (flushing first) up to timeoutNs. Returns true when signalled; a GL failure throws.
    bool wait(uint64_t timeoutNs = 5'000'000'000ull);

private:
    void release();
    GLsync sync_ = nullptr;
};

} // namespace gv::gl
