#include "gv/text_file.hpp"

#include "gv/error.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

namespace gv {

std::string readTextFile(const std::string& path, const std::string& what, size_t maxBytes) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(ErrorCode::Io, path + ": cannot read the " + what + ": cannot open it (" + std::strerror(errno) +
                                       "); check the path");
    std::string text;
    char chunk[65536];
    // Chunks rather than the stream's size: devices and pipes have none.
    while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
        text.append(chunk, size_t(in.gcount()));
        if (text.size() > maxBytes)
            throw Error(ErrorCode::BadFile, path + ": more than " + std::to_string(maxBytes >> 20) + " MiB; a " + what +
                                                " is a small text file: check the path");
    }
    if (in.bad()) throw Error(ErrorCode::Io, path + ": read error in the " + what);
    return text;
}

} // namespace gv
