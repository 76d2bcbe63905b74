#include "gv/shading.hpp"

#include "gv/error.hpp"
#include "gv/text_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace gv {

TransferFunction TransferFunction::fromPoints(std::vector<std::pair<float, glm::vec4>> points, size_t size) {
    if (points.empty())
        throw Error(ErrorCode::BadArgument, "TransferFunction::fromPoints: no points; give at least one (position, rgba)");
    if (size < 2) throw Error(ErrorCode::BadArgument, "TransferFunction::fromPoints: size must be >= 2");
    for (auto& p : points) p.first = std::clamp(p.first, 0.0f, 1.0f);
    std::stable_sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    TransferFunction tf;
    tf.table.resize(size);
    for (size_t i = 0; i < size; ++i) {
        const float x = float(i) / float(size - 1);
        auto hi = std::lower_bound(points.begin(), points.end(), x, [](const auto& p, float v) { return p.first < v; });
        if (hi == points.begin()) tf.table[i] = hi->second;
        else if (hi == points.end()) tf.table[i] = points.back().second;
        else {
            const auto lo = hi - 1;
            const float span = hi->first - lo->first;
            tf.table[i] = span > 0.0f ? glm::mix(lo->second, hi->second, (x - lo->first) / span) : hi->second;
        }
    }
    return tf;
}

std::vector<std::string> TransferFunction::presetNames() { return {"grey", "fire", "cool-warm", "bone"}; }

TransferFunction TransferFunction::preset(const std::string& name) {
    if (name == "grey") return fromPoints({{0.0f, {0, 0, 0, 0}}, {1.0f, {1, 1, 1, 1}}});
    if (name == "fire")
        return fromPoints({{0.0f, {0, 0, 0, 0}}, {0.25f, {0.5f, 0.05f, 0.0f, 0.05f}}, {0.5f, {0.9f, 0.3f, 0.0f, 0.3f}},
                           {0.75f, {1.0f, 0.75f, 0.2f, 0.7f}}, {1.0f, {1, 1, 0.9f, 1}}});
    if (name == "cool-warm")
        return fromPoints({{0.0f, {0.23f, 0.30f, 0.75f, 0.0f}}, {0.5f, {0.87f, 0.87f, 0.87f, 0.4f}},
                           {1.0f, {0.71f, 0.02f, 0.15f, 1.0f}}});
    if (name == "bone")
        return fromPoints({{0.0f, {0, 0, 0, 0}}, {0.3f, {0.55f, 0.25f, 0.2f, 0.0f}}, {0.45f, {0.8f, 0.5f, 0.4f, 0.15f}},
                           {0.7f, {0.95f, 0.9f, 0.8f, 0.8f}}, {1.0f, {1, 1, 1, 1}}});
    std::string names;
    for (const auto& n : presetNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error(ErrorCode::BadArgument, "unknown transfer-function preset '" + name + "'; choose one of " + names);
}

TransferFunction TransferFunction::load(const std::string& path) {
    std::istringstream in(readTextFile(path, "transfer-function file"));
    std::vector<std::pair<float, glm::vec4>> points;
    float domainMin = 0.0f, domainMax = 1.0f, opacityLength = 1.0f / 256.0f;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        line = line.substr(0, line.find('#'));
        std::istringstream fields(line);
        std::string first;
        if (!(fields >> first)) continue;
        const std::string where = path + ":" + std::to_string(number) + ": ";
        std::string rest;
        if (first == "domain") {
            if (!(fields >> domainMin >> domainMax) || (fields >> rest))
                throw Error(ErrorCode::BadFile, where + "\"domain\" needs two numbers: domain MIN MAX");
        } else if (first == "opacity-length") {
            if (!(fields >> opacityLength) || (fields >> rest))
                throw Error(ErrorCode::BadFile, where + "\"opacity-length\" needs one number > 0");
        } else {
            std::istringstream row(line);
            float x = 0.0f;
            glm::vec4 c(0.0f);
            if (!(row >> x >> c.r >> c.g >> c.b >> c.a) || (row >> rest) || !std::isfinite(x) || x < 0.0f || x > 1.0f)
                throw Error(ErrorCode::BadFile, where + "a row is \"POSITION R G B A\" with POSITION in [0, 1]; got \"" + line + "\"");
            for (int i = 0; i < 4; ++i)
                if (!(c[i] >= 0.0f && c[i] <= 1.0f))
                    throw Error(ErrorCode::BadFile, where + "colour and opacity must lie in [0, 1]; got \"" + line + "\"");
            points.push_back({x, c});
        }
    }
    if (points.size() < 2) throw Error(ErrorCode::BadFile, path + ": fewer than two \"POSITION R G B A\" rows; give at least two");
    TransferFunction tf = fromPoints(points, std::max<size_t>(points.size(), 256));
    tf.domainMin = domainMin;
    tf.domainMax = domainMax;
    tf.opacityLength = opacityLength;
    try {
        tf.validate();
    } catch (const Error& e) {
        throw Error(ErrorCode::BadFile, path + ": " + e.what());
    }
    return tf;
}

void TransferFunction::save(const std::string& path) const {
    validate();
    std::ofstream out(path);
    if (!out) throw Error(ErrorCode::Io, path + ": cannot create (" + std::strerror(errno) + "); check the directory");
    out.precision(9);
    out << "# gigavoxels transfer function: POSITION R G B A (straight colour, opacity per opacity-length)\n";
    out << "domain " << domainMin << " " << domainMax << "\nopacity-length " << opacityLength << "\n";
    for (size_t i = 0; i < table.size(); ++i)
        out << double(i) / double(table.size() - 1) << " " << table[i].r << " " << table[i].g << " " << table[i].b << " "
            << table[i].a << "\n";
    if (!out) throw Error(ErrorCode::Io, path + ": write failed; check the disk space");
}

glm::vec4 TransferFunction::lookup(float value) const {
    const float u = std::clamp((value - domainMin) / (domainMax - domainMin), 0.0f, 1.0f);
    // Texel centres at (i + 0.5) / size, clamped at the ends: what textureLod with GL_LINEAR and
    // GL_CLAMP_TO_EDGE gives.
    const float x = std::clamp(u * float(table.size()) - 0.5f, 0.0f, float(table.size() - 1));
    const size_t i = std::min(size_t(x), table.size() - 2);
    return glm::mix(table[i], table[i + 1], x - float(i));
}

void TransferFunction::validate() const {
    if (table.size() < 2)
        throw Error(ErrorCode::BadArgument, "TransferFunction::table has " + std::to_string(table.size()) +
                                                " entries; give at least 2 (e.g. TransferFunction::preset(\"grey\"))");
    if (!(domainMax > domainMin) || !std::isfinite(domainMin) || !std::isfinite(domainMax))
        throw Error(ErrorCode::BadArgument, "TransferFunction domain [" + std::to_string(domainMin) + ", " +
                                                std::to_string(domainMax) + "] is empty or not finite; set domainMax > domainMin");
    if (!(opacityLength > 0.0f) || !std::isfinite(opacityLength))
        throw Error(ErrorCode::BadArgument, "TransferFunction::opacityLength must be a positive tree-space length");
    for (size_t i = 0; i < table.size(); ++i)
        for (int c = 0; c < 4; ++c)
            if (!(table[i][c] >= 0.0f && table[i][c] <= 1.0f))
                throw Error(ErrorCode::BadArgument, "TransferFunction::table[" + std::to_string(i) +
                                                        "] has a component outside [0, 1]; clamp the colours and opacities");
}

} // namespace gv
