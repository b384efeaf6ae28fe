// codec_report.cpp - per-mesh figures of the codec: sizes, times, fit, and
// PSNR over the semi-regular vertices at fixed rates, scaled and unscaled.
//
//   codec_report [MESH...]   (default: every mesh in ../shared/meshes)
//
// Rates are bits per vertex of the *input* mesh, file bits counted from the
// first byte (head included); chunks chosen view-independently.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <dirent.h>
#include <string>
#include <vector>

#include "srmesh.h"
#include "srmesh_encoder.hpp"
#include "client.hpp"

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

using Decoder = srm_test::Client;

// PSNR of vertex positions at a total byte budget against the full rate.
double psnr_at(const std::vector<uint8_t> &f, const std::vector<float> &ref, double diag, uint64_t budget) {
    Decoder dec(f, Decoder::kFinest);
    if (budget < dec.info.head_size) return NAN;
    dec.spend(budget - dec.info.head_size, nullptr, nullptr, true);
    const srm_mesh m = dec.reconstruct();
    double se = 0;
    for (size_t i = 0; i < ref.size(); ++i) se += (double(m.positions[i]) - ref[i]) * (double(m.positions[i]) - ref[i]);
    const double rms = std::sqrt(se / (ref.size() / 3));
    return rms > 0 ? 20 * std::log10(diag / rms) : INFINITY;
}

std::vector<std::string> shared() {
    std::vector<std::string> out;
    if (DIR *d = opendir("../shared/meshes")) {
        while (dirent *e = readdir(d)) {
            const std::string n = e->d_name;
            for (const char *x : {".obj", ".ply", ".off", ".glb", ".m"})
                if (n.size() > std::string(x).size() && n.compare(n.size() - std::string(x).size(), std::string::npos, x) == 0 &&
                    n != "fandisk.m" && n != "Box_Draco.glb")
                    out.push_back("../shared/meshes/" + n);
        }
        closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string fmt(double v) {
    char b[32];
    if (std::isnan(v)) return "  head";
    std::snprintf(b, sizeof b, "%6.1f", v);
    return b;
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> files(argv + 1, argv + argc);
    if (files.empty()) files = shared();
    const double rates[] = {0.25, 0.5, 1, 2, 4, 8};
    std::printf("%-22s %7s %8s %5s %6s %5s %6s %5s %4s %6s %7s %6s | %-41s | %-41s\n", "mesh", "faces", "bytes", "base",
                "head", "bpv", "index", "%", "lay", "enc s", "dec ms", "fit dB", "PSNR scaled @0.25/0.5/1/2/4/8 bpv",
                "PSNR unscaled @0.25/0.5/1/2/4/8 bpv");
    for (const std::string &path : files) {
        try {
            const srm::Mesh mesh = srm::load_mesh(path);
            std::string cols[2];
            srm::EncodeReport rep;
            std::vector<uint8_t> file;
            double dec_ms = 0;
            for (int scaled = 1; scaled >= 0; --scaled) {
                srm::EncodeOptions o;
                o.scaled = scaled;
                if (!scaled) {  // the same mesh coded without scaling: the scaled file's base and levels
                    o.levels = int(rep.levels);
                    o.base_faces = int(rep.base_faces);
                }
                srm::EncodeReport r;
                const double t0 = now();
                std::vector<uint8_t> f = srm::encode(mesh, o, &r);
                r.seconds = now() - t0;
                // Full decode time: median of 5.
                std::vector<double> t;
                std::vector<float> ref;
                double diag = 0;
                for (int i = 0; i < 5; ++i) {
                    const double a = now();
                    Decoder dec(f, Decoder::kFinest);
                    dec.feed_all();
                    const srm_mesh m = dec.reconstruct();
                    t.push_back(now() - a);
                    if (i == 0) {
                        ref.assign(m.positions, m.positions + 3 * size_t(m.num_vertices));
                        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
                        for (size_t k = 0; k < ref.size(); ++k) {
                            lo[k % 3] = std::min(lo[k % 3], double(ref[k]));
                            hi[k % 3] = std::max(hi[k % 3], double(ref[k]));
                        }
                        diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                         (hi[2] - lo[2]) * (hi[2] - lo[2]));
                    }
                }
                std::sort(t.begin(), t.end());
                for (double bpv : rates) {
                    const uint64_t budget = uint64_t(bpv * double(r.input_vertices) / 8.0);
                    cols[1 - scaled] += fmt(psnr_at(f, ref, diag, budget)) + " ";
                }
                if (scaled) {
                    rep = r;
                    file = f;
                    dec_ms = t[2] * 1e3;
                }
            }
            std::string name = path.substr(path.find_last_of('/') + 1);
            std::printf("%-22s %7zu %8zu %5zu %6zu %5.2f %6zu %5.2f %4zu %6.2f %7.2f %6.1f | %s | %s\n", name.c_str(),
                        rep.input_faces, rep.file_bytes, rep.base_bytes, rep.head_bytes,
                        8.0 * double(rep.head_bytes) / double(rep.input_vertices), rep.index_bytes,
                        100.0 * double(rep.index_bytes) / double(rep.file_bytes), rep.layers, rep.seconds, dec_ms,
                        rep.fit_psnr, cols[0].c_str(), cols[1].c_str());
            std::fflush(stdout);
        } catch (const std::exception &e) {
            std::printf("%-22s error: %s\n", path.c_str(), e.what());
        }
    }
    std::printf("(bytes: whole container; head: header + base mesh + index part 0, and its bits per input vertex;\n"
                " index: all index parts, and their share of the file; lay: layers; PSNR: vertex positions against\n"
                " the full-rate mesh over its bounding-box diagonal, chunks and index parts chosen as a client would;\n"
                " 'head': the rate is below the head, nothing to choose)\n");
    return 0;
}
