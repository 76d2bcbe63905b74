// Headless and windowed OpenGL 4.5 core contexts behind one interface.
//
// Backends (ContextDesc::backend, or the GV_GL_BACKEND environment variable):
//   egl         EGL surfaceless platform (Mesa). The default headless path.
//   egl-device  EGL device platform; prefers an NVIDIA device when one is present.
//   osmesa      Mesa's off-screen library (software).
//   glfw        A GLFW window (hidden unless ContextDesc::visible).
// Auto order: an NVIDIA GPU through egl-device, else egl, else egl-device (any device),
// else osmesa, else glfw. When none works, Context::create throws ErrorCode::NoContext with
// one line per backend tried and why it failed.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

struct GLFWwindow;

namespace gv::gl {

enum class Backend { Auto, EglSurfaceless, EglDevice, OSMesa, Glfw };

const char* backendName(Backend backend);                  // "egl", "egl-device", ...
std::optional<Backend> parseBackend(std::string_view name); // inverse of backendName, plus "auto"

struct ContextDesc {
    Backend backend = Backend::Auto;  // Auto also honours GV_GL_BACKEND
    int width = 640;                  // window size (glfw) / drawable size (osmesa)
    int height = 480;
    bool visible = false;             // glfw: show the window
#ifdef NDEBUG
    bool debug = false;               // KHR_debug messages to the library log (GV_GL_DEBUG=1 too)
#else
    bool debug = true;                // debug builds route KHR_debug to the library log
#endif
    const char* title = "GigaVoxels-GL";
};

struct ContextInfo {
    Backend backend = Backend::Auto;
    std::string vendor, renderer, version, glslVersion;
    bool isSoftware = false;          // llvmpipe / softpipe / swrast (isSoftwareRenderer)
};

// Whether a GL_RENDERER string names one of Mesa's software rasterizers (llvmpipe, softpipe,
// swrast): all memory is host memory there, and the cost of a frame is the rays it traces.
bool isSoftwareRenderer(const std::string& renderer);

class Context {
public:
    // Throws gv::Error(ErrorCode::NoContext) listing every backend tried.
    static std::unique_ptr<Context> create(const ContextDesc& desc = {});

    virtual ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    Backend backend() const { return info_.backend; }
    const ContextInfo& info() const { return info_; }

    // Makes this context current on the calling thread and (re)loads GL entry points.
    void makeCurrent();
    virtual void swapBuffers() {}
    virtual GLFWwindow* window() const { return nullptr; }

protected:
    Context() = default;
    virtual void makeCurrentNative() = 0;
    virtual void* procAddress(const char* name) = 0;
    // Called once by create(): loads GL, checks the version, fills info_, installs debug output.
    void finishCreation(Backend backend, bool debug);

private:
    ContextInfo info_;
};

} // namespace gv::gl
