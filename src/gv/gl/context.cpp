#include "gv/gl/context.hpp"

#include "gv/error.hpp"
#include "gv/gl/gl.hpp"
#include "gv/log.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#if GV_HAVE_OSMESA
#include <GL/osmesa.h> // after glad/gl.h: glad's guard keeps the system GL/gl.h out
#endif
#if GV_HAVE_GLFW
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#endif

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <vector>

namespace gv::gl {

const char* backendName(Backend backend) {
    switch (backend) {
    case Backend::Auto: return "auto";
    case Backend::EglSurfaceless: return "egl";
    case Backend::EglDevice: return "egl-device";
    case Backend::OSMesa: return "osmesa";
    case Backend::Glfw: return "glfw";
    }
    return "?";
}

std::optional<Backend> parseBackend(std::string_view name) {
    for (Backend b : {Backend::Auto, Backend::EglSurfaceless, Backend::EglDevice, Backend::OSMesa,
                      Backend::Glfw}) {
        if (name == backendName(b)) return b;
    }
    return std::nullopt;
}

namespace {

// The context whose entry points glad currently holds; switching contexts reloads them,
// since OSMesa and EGL hand out different function pointers.
const Context* g_loadedContext = nullptr;

// A failed attempt of one backend: the reason goes into the NoContext message.
struct BackendFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

std::string eglErrorString(EGLint error) {
    switch (error) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error 0x" + std::to_string(error);
    }
}

bool hasExtension(const char* list, const char* name) {
    if (!list) return false;
    const size_t n = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
        const bool startOk = p == list || p[-1] == ' ';
        const bool endOk = p[n] == '\0' || p[n] == ' ';
        if (startOk && endOk) return true;
    }
    return false;
}

// [SECTION] EGL (surfaceless and device platforms)
class EglContext final : public Context {
public:
    // nvidiaOnly: accept only a device that exposes EGL_NV_device_cuda (the Auto probe).
    EglContext(Backend backend, bool nvidiaOnly, bool debug) {
        auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!getPlatformDisplay) throw BackendFailure("eglGetPlatformDisplayEXT is not available");

        if (backend == Backend::EglSurfaceless) {
            display_ = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
            if (display_ == EGL_NO_DISPLAY)
                throw BackendFailure("no surfaceless display (" + eglErrorString(eglGetError()) + ")");
            initialize(debug);
        } else {
            auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(
                eglGetProcAddress("eglQueryDevicesEXT"));
            auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
                eglGetProcAddress("eglQueryDeviceStringEXT"));
            if (!queryDevices || !queryDeviceString)
                throw BackendFailure("EGL_EXT_device_enumeration is not available");
            EGLDeviceEXT devices[16];
            EGLint count = 0;
            if (!queryDevices(16, devices, &count) || count == 0)
                throw BackendFailure("no EGL device found");
            // NVIDIA devices first, then the others in enumeration order.
            std::vector<EGLDeviceEXT> order;
            for (int pass = 0; pass < 2; ++pass) {
                for (EGLint i = 0; i < count; ++i) {
                    const bool nv = hasExtension(queryDeviceString(devices[i], EGL_EXTENSIONS),
                                                 "EGL_NV_device_cuda");
                    if ((pass == 0) == nv) order.push_back(devices[i]);
                }
                if (nvidiaOnly) break;
            }
            if (order.empty()) throw BackendFailure("no NVIDIA EGL device among " + std::to_string(count));
            std::string reasons;
            for (EGLDeviceEXT device : order) {
                display_ = getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, device, nullptr);
                if (display_ == EGL_NO_DISPLAY) continue;
                try {
                    initialize(debug);
                    break;
                } catch (const BackendFailure& e) {
                    reasons += std::string(reasons.empty() ? "" : "; ") + e.what();
                    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
                    context_ = EGL_NO_CONTEXT;
                    eglTerminate(display_);
                    display_ = EGL_NO_DISPLAY;
                }
            }
            if (context_ == EGL_NO_CONTEXT) throw BackendFailure("no EGL device gave a context: " + reasons);
        }
        finishCreation(backend, debug);
    }

    ~EglContext() override {
        if (display_ != EGL_NO_DISPLAY) {
            eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
            eglTerminate(display_);
        }
    }

private:
    void initialize(bool debug) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display_, &major, &minor))
            throw BackendFailure("eglInitialize failed (" + eglErrorString(eglGetError()) + ")");
        if (!eglBindAPI(EGL_OPENGL_API)) throw BackendFailure("eglBindAPI(EGL_OPENGL_API) failed");
        const char* extensions = eglQueryString(display_, EGL_EXTENSIONS);
        if (!hasExtension(extensions, "EGL_KHR_surfaceless_context"))
            throw BackendFailure("display lacks EGL_KHR_surfaceless_context");
        // No surface is ever made, so no config is needed where the display allows it.
        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
            const EGLint configAttribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                            EGL_OPENGL_BIT, EGL_NONE};
            EGLint n = 0;
            if (!eglChooseConfig(display_, configAttribs, &config, 1, &n) || n == 0)
                throw BackendFailure("no EGL config for desktop OpenGL");
        }
        const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_CONTEXT_OPENGL_DEBUG, debug ? EGL_TRUE : EGL_FALSE,
                                         EGL_NONE};
        context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, contextAttribs);
        if (context_ == EGL_NO_CONTEXT)
            throw BackendFailure("no OpenGL 4.5 core context (" + eglErrorString(eglGetError()) + ")");
        makeCurrentNative();
    }

    void makeCurrentNative() override {
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
            throw BackendFailure("eglMakeCurrent failed (" + eglErrorString(eglGetError()) + ")");
    }

    void* procAddress(const char* name) override {
        return reinterpret_cast<void*>(eglGetProcAddress(name));
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
};

// [SECTION] Libraries opened at run time
// OSMesa and GLFW are opened when their backend is asked for, not linked: a program that
// renders through EGL needs neither installed, and the installed package records no path to
// them (find_package(gigavoxels COMPONENTS core) looks for neither). Their headers, found at
// build time, give the types and constants. A library stays open for the life of the process
// (Mesa and GLFW keep global state that a dlclose would leave dangling).
#if GV_HAVE_OSMESA || GV_HAVE_GLFW
class RuntimeLibrary {
public:
    RuntimeLibrary(std::initializer_list<const char*> sonames, const char* debianPackage) {
        std::string tried;
        for (const char* soname : sonames) {
            if ((handle_ = dlopen(soname, RTLD_NOW | RTLD_LOCAL))) {
                name_ = soname;
                return;
            }
            const char* why = dlerror();
            tried += std::string(tried.empty() ? "" : "; ") + (why ? why : soname);
        }
        problem_ = "cannot open " + std::string(*sonames.begin()) + " (" + tried + "): install the Debian package " +
                   debianPackage;
    }
    // The function `symbol` as type F; throws BackendFailure when the library or the symbol is missing.
    template <class F>
    F get(const char* symbol) const {
        if (!handle_) throw BackendFailure(problem_);
        void* address = dlsym(handle_, symbol);
        if (!address) throw BackendFailure(name_ + " has no " + symbol + ": it is older than this library needs");
        return reinterpret_cast<F>(address);
    }

private:
    void* handle_ = nullptr;
    std::string name_, problem_;
};
#endif

// [SECTION] OSMesa
#if GV_HAVE_OSMESA
struct OSMesaApi {
    decltype(&OSMesaCreateContextAttribs) createContextAttribs;
    decltype(&OSMesaDestroyContext) destroyContext;
    decltype(&OSMesaMakeCurrent) makeCurrent;
    decltype(&OSMesaGetProcAddress) getProcAddress;
};

const OSMesaApi& osmesa() {
    static const RuntimeLibrary library({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, "libosmesa6");
    static const OSMesaApi api{library.get<decltype(&OSMesaCreateContextAttribs)>("OSMesaCreateContextAttribs"),
                               library.get<decltype(&OSMesaDestroyContext)>("OSMesaDestroyContext"),
                               library.get<decltype(&OSMesaMakeCurrent)>("OSMesaMakeCurrent"),
                               library.get<decltype(&OSMesaGetProcAddress)>("OSMesaGetProcAddress")};
    return api;
}

class OSMesaBackend final : public Context {
public:
    OSMesaBackend(int width, int height, bool debug)
        : width_(width > 0 ? width : 1), height_(height > 0 ? height : 1),
          pixels_(size_t(width_) * size_t(height_) * 4) {
        const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24,
                               OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                               OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
        context_ = osmesa().createContextAttribs(attribs, nullptr);
        if (!context_) throw BackendFailure("OSMesaCreateContextAttribs refused a 4.5 core context");
        makeCurrentNative();
        finishCreation(Backend::OSMesa, debug);
    }
    ~OSMesaBackend() override {
        if (context_) osmesa().destroyContext(context_);
    }

private:
    void makeCurrentNative() override {
        if (!osmesa().makeCurrent(context_, pixels_.data(), GL_UNSIGNED_BYTE, width_, height_))
            throw BackendFailure("OSMesaMakeCurrent failed");
    }
    void* procAddress(const char* name) override {
        return reinterpret_cast<void*>(osmesa().getProcAddress(name));
    }

    OSMesaContext context_ = nullptr;
    int width_, height_;
    std::vector<unsigned char> pixels_; // OSMesa insists on a colour buffer
};
#endif

// [SECTION] GLFW
#if GV_HAVE_GLFW
// The functions the backend calls. A program that also links GLFW (the examples' windows) gets
// the same library: dlopen returns the copy already loaded.
struct GlfwApi {
    decltype(&glfwSetErrorCallback) setErrorCallback;
    decltype(&glfwInit) init;
    decltype(&glfwTerminate) terminate;
    decltype(&glfwWindowHint) windowHint;
    decltype(&glfwCreateWindow) createWindow;
    decltype(&glfwDestroyWindow) destroyWindow;
    decltype(&glfwSwapBuffers) swapBuffers;
    decltype(&glfwMakeContextCurrent) makeContextCurrent;
    decltype(&glfwGetProcAddress) getProcAddress;
};

const GlfwApi& glfw() {
    static const RuntimeLibrary library({"libglfw.so.3", "libglfw.so"}, "libglfw3");
    static const GlfwApi api{library.get<decltype(&glfwSetErrorCallback)>("glfwSetErrorCallback"),
                             library.get<decltype(&glfwInit)>("glfwInit"),
                             library.get<decltype(&glfwTerminate)>("glfwTerminate"),
                             library.get<decltype(&glfwWindowHint)>("glfwWindowHint"),
                             library.get<decltype(&glfwCreateWindow)>("glfwCreateWindow"),
                             library.get<decltype(&glfwDestroyWindow)>("glfwDestroyWindow"),
                             library.get<decltype(&glfwSwapBuffers)>("glfwSwapBuffers"),
                             library.get<decltype(&glfwMakeContextCurrent)>("glfwMakeContextCurrent"),
                             library.get<decltype(&glfwGetProcAddress)>("glfwGetProcAddress")};
    return api;
}

class GlfwBackend final : public Context {
public:
    GlfwBackend(const ContextDesc& desc, bool debug) {
        glfw().setErrorCallback([](int, const char* message) { lastGlfwError() = message; });
        if (!glfw().init()) throw BackendFailure("glfwInit failed: " + lastGlfwError());
        glfw().windowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfw().windowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfw().windowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfw().windowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfw().windowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug ? GLFW_TRUE : GLFW_FALSE);
        glfw().windowHint(GLFW_VISIBLE, desc.visible ? GLFW_TRUE : GLFW_FALSE);
        window_ = glfw().createWindow(desc.width > 0 ? desc.width : 64, desc.height > 0 ? desc.height : 64,
                                   desc.title, nullptr, nullptr);
        if (!window_) {
            glfw().terminate();
            throw BackendFailure("glfwCreateWindow failed: " + lastGlfwError());
        }
        makeCurrentNative();
        finishCreation(Backend::Glfw, debug);
    }
    ~GlfwBackend() override {
        glfw().destroyWindow(window_);
        glfw().terminate();
    }
    void swapBuffers() override { glfw().swapBuffers(window_); }
    GLFWwindow* window() const override { return window_; }

private:
    static std::string& lastGlfwError() {
        static std::string error = "unknown error";
        return error;
    }
    void makeCurrentNative() override { glfw().makeContextCurrent(window_); }
    void* procAddress(const char* name) override {
        return reinterpret_cast<void*>(glfw().getProcAddress(name));
    }
    GLFWwindow* window_ = nullptr;
};
#endif

std::unique_ptr<Context> createBackend(Backend backend, [[maybe_unused]] const ContextDesc& desc, bool debug,
                                       bool nvidiaOnly) {
    switch (backend) {
    case Backend::EglSurfaceless:
    case Backend::EglDevice: return std::make_unique<EglContext>(backend, nvidiaOnly, debug);
    case Backend::OSMesa:
#if GV_HAVE_OSMESA
        return std::make_unique<OSMesaBackend>(desc.width, desc.height, debug);
#else
        throw BackendFailure("not built in (configure with OSMesa, Debian package libosmesa6-dev)");
#endif
    case Backend::Glfw:
#if GV_HAVE_GLFW
        return std::make_unique<GlfwBackend>(desc, debug);
#else
        throw BackendFailure("not built in (configure with GLFW, Debian package libglfw3-dev)");
#endif
    case Backend::Auto: break;
    }
    throw BackendFailure("no such backend");
}

void GLAPIENTRY debugCallback(GLenum, GLenum type, GLuint id, GLenum severity, GLsizei,
                              const GLchar* message, const void*) {
    const LogLevel level = severity == GL_DEBUG_SEVERITY_HIGH || type == GL_DEBUG_TYPE_ERROR
                               ? LogLevel::Error
                           : severity == GL_DEBUG_SEVERITY_MEDIUM ? LogLevel::Warning
                                                                  : LogLevel::Debug;
    log(level, "GL debug #" + std::to_string(id) + ": " + message);
}

} // namespace

Context::~Context() {
    if (g_loadedContext == this) g_loadedContext = nullptr;
}

void Context::makeCurrent() {
    makeCurrentNative();
    if (g_loadedContext != this) {
        gladLoadGLUserPtr(
            [](void* self, const char* name) {
                return reinterpret_cast<GLADapiproc>(static_cast<Context*>(self)->procAddress(name));
            },
            this);
        g_loadedContext = this;
    }
}

bool isSoftwareRenderer(const std::string& renderer) {
    for (const char* sw : {"llvmpipe", "softpipe", "swrast"})
        if (renderer.find(sw) != std::string::npos) return true;
    return false;
}

void Context::finishCreation(Backend backend, bool debug) {
    g_loadedContext = nullptr;
    makeCurrent();
    if (!GLAD_GL_VERSION_4_5) throw BackendFailure("the context is older than OpenGL 4.5");
    info_.backend = backend;
    auto str = [](GLenum e) {
        const GLubyte* s = glGetString(e);
        return std::string(s ? reinterpret_cast<const char*>(s) : "");
    };
    info_.vendor = str(GL_VENDOR);
    info_.renderer = str(GL_RENDERER);
    info_.version = str(GL_VERSION);
    info_.glslVersion = str(GL_SHADING_LANGUAGE_VERSION);
    info_.isSoftware = isSoftwareRenderer(info_.renderer);
    if (debug) {
        glEnable(GL_DEBUG_OUTPUT);
        glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        glDebugMessageCallback(debugCallback, nullptr);
    }
    logDebug(std::string("GL context: ") + backendName(backend) + ", " + info_.renderer + ", " +
             info_.version);
}

std::unique_ptr<Context> Context::create(const ContextDesc& desc) {
    Backend requested = desc.backend;
    if (requested == Backend::Auto) {
        if (const char* env = std::getenv("GV_GL_BACKEND"); env && *env) {
            auto parsed = parseBackend(env);
            if (!parsed)
                throw Error(ErrorCode::BadArgument,
                            std::string("GV_GL_BACKEND=") + env +
                                " is not a backend; use one of egl, egl-device, osmesa, glfw, auto");
            requested = *parsed;
        }
    }
    bool debug = desc.debug;
    if (const char* env = std::getenv("GV_GL_DEBUG"); env && std::strcmp(env, "1") == 0) debug = true;

    struct Attempt { Backend backend; bool nvidiaOnly; };
    const std::vector<Attempt> attempts =
        requested == Backend::Auto
            ? std::vector<Attempt>{{Backend::EglDevice, true}, {Backend::EglSurfaceless, false},
                                   {Backend::EglDevice, false}, {Backend::OSMesa, false},
                                   {Backend::Glfw, false}}
            : std::vector<Attempt>{{requested, false}};

    std::string reasons;
    for (const Attempt& a : attempts) {
        try {
            return createBackend(a.backend, desc, debug, a.nvidiaOnly);
        } catch (const BackendFailure& e) {
            reasons += std::string("\n  ") + backendName(a.backend) +
                       (a.nvidiaOnly ? " (NVIDIA only)" : "") + ": " + e.what();
        }
    }
    throw Error(ErrorCode::NoContext,
                "no OpenGL 4.5 core context could be created; tried:" + reasons +
                    "\nInstall Mesa (Debian packages libegl1 libgl1-mesa-dri libosmesa6) or pick "
                    "a backend with GV_GL_BACKEND=egl|egl-device|osmesa|glfw.");
}

} // namespace gv::gl
