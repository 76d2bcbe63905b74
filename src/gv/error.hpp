// Errors of the library: one enumerated list, one exception type.
// Every message says what failed, where (file, field, backend) and what the user can do.
#pragma once

#include <stdexcept>
#include <string>

namespace gv {

enum class ErrorCode {
    NoContext,          // no GL backend could create a 4.5 core context
    BadArgument,        // a description struct holds an invalid value
    ShaderInclude,      // an #include could not be resolved
    ShaderCompile,      // GLSL compile or link failure (message names file:line)
    GlError,            // an unexpected GL error or failed GL object creation
    Io,                 // a file could not be read or written
    BadFile,            // a file was read but its content is invalid
    OutOfMemory,        // a pool or buffer allocation was refused
    ProducerFailed,     // a producer threw or answered what cannot be; its jobs were given back
};

const char* errorCodeName(ErrorCode code);

class Error : public std::runtime_error {
public:
    Error(ErrorCode code, const std::string& message)
        : std::runtime_error(message), code_(code) {}
    ErrorCode code() const { return code_; }

private:
    ErrorCode code_;
};

} // namespace gv
