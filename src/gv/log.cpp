#include "gv/log.hpp"
#include "gv/error.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace gv {

namespace {

struct LogState {
    std::mutex mutex;
    LogSink sink;
    LogLevel level = LogLevel::Info;
    LogState() {
        const char* env = std::getenv("GV_LOG");
        if (env && std::strcmp(env, "debug") == 0) level = LogLevel::Debug;
    }
};

LogState& state() {
    static LogState s;
    return s;
}

const char* levelName(LogLevel level) {
    switch (level) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warning: return "warning";
    case LogLevel::Error: return "error";
    }
    return "?";
}

} // namespace

void setLogSink(LogSink sink) {
    std::lock_guard<std::mutex> lock(state().mutex);
    state().sink = std::move(sink);
}

void setLogLevel(LogLevel level) {
    std::lock_guard<std::mutex> lock(state().mutex);
    state().level = level;
}

bool logEnabled(LogLevel level) {
    LogState& s = state();
    std::lock_guard<std::mutex> lock(s.mutex);
    return level >= s.level;
}

void log(LogLevel level, const std::string& message) {
    LogState& s = state();
    std::lock_guard<std::mutex> lock(s.mutex);
    if (level < s.level) return;
    if (s.sink) {
        s.sink(level, message);
        return;
    }
    std::fprintf(stderr, "[gv %s] %s\n", levelName(level), message.c_str());
}

const char* errorCodeName(ErrorCode code) {
    switch (code) {
    case ErrorCode::NoContext: return "NoContext";
    case ErrorCode::BadArgument: return "BadArgument";
    case ErrorCode::ShaderInclude: return "ShaderInclude";
    case ErrorCode::ShaderCompile: return "ShaderCompile";
    case ErrorCode::GlError: return "GlError";
    case ErrorCode::Io: return "Io";
    case ErrorCode::BadFile: return "BadFile";
    case ErrorCode::OutOfMemory: return "OutOfMemory";
    case ErrorCode::ProducerFailed: return "ProducerFailed";
    }
    return "Unknown";
}

} // namespace gv
