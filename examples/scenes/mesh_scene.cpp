#include "mesh_scene.hpp"

#include <gv/data/mesh_file.hpp>
#include <gv/volume.hpp>

#include <chrono>
#include <cstdio>

namespace gvexample {

std::shared_ptr<gv::MeshProducer> makeMeshProducer(const MeshSceneParams& params, const gv::Mesh* mesh) {
    gv::Mesh loaded;
    if (mesh) {
        loaded = *mesh;
    } else {
        const std::string path = params.meshFile.empty() ? gv::bundledMeshPath("bunny.ply") : params.meshFile;
        loaded = gv::loadMesh(path).mesh;
    }
    const auto start = std::chrono::steady_clock::now();
    auto bvh = std::make_shared<const gv::MeshBvh>(std::move(loaded));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::printf("mesh '%s': %zu triangles, %zu vertices, BVH of %zu nodes built in %.0f ms\n", bvh->mesh().source.c_str(),
                bvh->mesh().triangles.size(), bvh->mesh().positions.size(), bvh->nodes().size(), ms);
    gv::MeshProducerDesc desc;
    desc.mode = params.mode;
    return std::make_shared<gv::MeshProducer>(std::vector<gv::MeshInstance>{{bvh, glm::mat4(1.0f)}}, desc);
}

Scene meshScene(const std::shared_ptr<gv::MeshProducer>& producer, const std::string& name) {
    Scene scene;
    scene.producer = producer;
    scene.configure = [producer](gv::VolumeDesc& desc) {
        desc.tree = producer->treeDesc(desc.tree);
        desc.shading = producer->shadingDesc();
    };
    scene.finish = [producer, name](gv::Volume& volume) {
        const std::vector<gv::MeshOracleCounts> levels = producer->oracleCountsByLevel();
        for (size_t level = 0; level < levels.size(); ++level) {
            const gv::MeshOracleCounts& c = levels[level];
            const double total = double(std::max<uint64_t>(c.total(), 1));
            std::printf("gv-%s: level %zu oracle: %llu answers, %.1f %% empty, %.1f %% constant, %.1f %% data\n", name.c_str(),
                        level, (unsigned long long)c.total(), 100.0 * double(c.empty) / total,
                        100.0 * double(c.constant) / total, 100.0 * double(c.data) / total);
        }
        const gv::ProducerTotals t = volume.producerTotals();
        std::printf("gv-%s: %llu bricks produced (kept), %llu uniform (%llu empty that the oracle could have answered empty)\n",
                    name.c_str(), (unsigned long long)t.bricksData, (unsigned long long)t.bricksUniform,
                    (unsigned long long)t.bricksFoundEmpty);
    };
    return scene;
}

} // namespace gvexample
