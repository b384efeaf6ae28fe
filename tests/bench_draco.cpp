// bench_draco.cpp - decode speed of the C99 Draco decoder against libdraco
// on the same streams, measured in the same run.
//
//   bench_draco [MESH...]     (default: the largest shared meshes, or a
//                              generated icosphere when they are absent)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "draco/compression/decode.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"

namespace {

double now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

template <class F>
double median_seconds(int reps, F f) {
    std::vector<double> t;
    for (int i = 0; i < reps; ++i) {
        const double t0 = now();
        f();
        t.push_back(now() - t0);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

void bench(const std::string &name, const srm::Mesh &mesh, const srm::DracoOptions &o, const char *label) {
    const std::vector<uint8_t> stream = srm::encode_draco(mesh, o);
    srm_draco_info info;
    if (srm_draco_probe(stream.data(), stream.size(), &info) != SRM_OK) throw srm::Error("probe failed");
    std::vector<uint8_t> ws(srm_draco_workspace_size(&info));
    std::vector<float> xyz(3 * mesh.num_vertices());
    srm_draco_mesh m;
    const int reps = 15;
    const double ours = median_seconds(reps, [&] {
        if (srm_draco_decode(stream.data(), stream.size(), ws.data(), ws.size(), &m) != SRM_OK) throw srm::Error("decode failed");
        srm_grid_to_float(&m.grid, m.positions, m.info.num_points, xyz.data());
    });
    bool libdraco_ok = true;
    const double theirs = median_seconds(reps, [&] {
        draco::DecoderBuffer buf;
        buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
        draco::Decoder dec;
        libdraco_ok = dec.DecodeMeshFromBuffer(&buf).ok();
    });
    std::printf("%-34s %-26s %7zu %8zu %9.3f %9.3f %7.2f %8.1f %7.1f\n", name.c_str(), label, mesh.num_faces(),
                stream.size(), ours * 1e3, libdraco_ok ? theirs * 1e3 : 0.0, libdraco_ok ? theirs / ours : 0.0,
                mesh.num_vertices() / ours / 1e6, static_cast<double>(ws.size()) / mesh.num_vertices());
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> files(argv + 1, argv + argc);
    if (files.empty())
        for (const char *f : {"../shared/meshes/horse.ply", "../shared/meshes/armadillo.obj", "../shared/meshes/bun_zipper.ply"})
            if (std::FILE *fp = std::fopen(f, "rb")) {
                std::fclose(fp);
                files.push_back(f);
            }
    std::printf("Draco base-mesh decode, median of 15 runs; libdraco measured in the same run.\n");
    std::printf("ratio = libdraco time / srmesh time (above 1: srmesh is faster).\n\n");
    std::printf("%-34s %-26s %7s %8s %9s %9s %7s %8s %7s\n", "mesh", "coding", "faces", "bytes", "srm ms", "draco ms",
                "ratio", "Mvert/s", "ws B/v");
    try {
        std::vector<std::pair<std::string, srm::Mesh>> meshes;
        for (const std::string &f : files) meshes.emplace_back(f, srm::load_mesh(f));
        if (meshes.empty()) meshes.emplace_back("generated icosphere(6)", srm::make_icosphere(6));
        for (const auto &nm : meshes) {
            using O = srm::DracoOptions;
            O o;
            bench(nm.first, nm.second, o, "eb, parallelogram");
            o.traversal = O::Traversal::valence;
            bench(nm.first, nm.second, o, "eb valence, parallelogram");
            o.prediction = O::Prediction::multi_parallelogram;
            o.speed = 1;
            bench(nm.first, nm.second, o, "eb valence, multi");
            o = O();
            o.method = O::Method::sequential;
            o.prediction = O::Prediction::difference;
            bench(nm.first, nm.second, o, "rANS, difference");
            o.compress_connectivity = false;
            o.entropy_code_positions = false;
            bench(nm.first, nm.second, o, "plain");
            o.compress_connectivity = true;
            o.entropy_code_positions = true;
            o.quantization_bits = 20;
            bench(nm.first, nm.second, o, "rANS, 20 bits");
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_draco: %s\n", e.what());
        return 1;
    }
    return 0;
}
