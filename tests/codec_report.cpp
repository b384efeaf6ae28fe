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

namespace {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Decoder {
    srm_info info{};
    std::vector<uint8_t> ws;
    srm_decoder *d = nullptr;
    explicit Decoder(const std::vector<uint8_t> &f) {
        srm_read_header(f.data(), f.size(), &info);
        ws.resize(srm_decoder_workspace_size(&info, info.levels));
        if (srm_decoder_init(&d, ws.data(), ws.size(), f.data(), f.size(), info.levels) != SRM_OK)
            throw srm::Error("decoder init failed");
    }
};

// PSNR of vertex positions at a total byte budget against the full rate.
double psnr_at(const std::vector<uint8_t> &f, const std::vector<float> &ref, double diag, uint64_t budget) {
    Decoder dec(f);
    if (budget < dec.info.head_size) return NAN;
    std::vector<uint8_t> sws(srm_select_workspace_size(dec.info.num_trees, dec.info.num_chunks));
    std::vector<uint32_t> target(dec.info.num_trees);
    uint64_t spent;
    srm_tables t;
    srm_decoder_tables(dec.d, &t);
    srm_select(&t, nullptr, nullptr, budget - dec.info.head_size, sws.data(), sws.size(), target.data(), &spent);
    uint32_t n = 0;
    srm_select_ranges(&t, nullptr, target.data(), nullptr, 0, &n);
    std::vector<srm_range> r(n);
    srm_select_ranges(&t, nullptr, target.data(), r.data(), n, &n);
    r.resize(n);
    for (const srm_range &x : r) srm_decoder_feed(dec.d, x.offset, f.data() + x.offset, x.size);
    srm_mesh m;
    srm_decoder_reconstruct(dec.d, &m);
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
    const double rates[] = {1, 2, 4, 8};
    std::printf("%-22s %7s %8s %6s %6s %6s %7s %6s | %-27s | %-27s\n", "mesh", "faces", "bytes", "base", "index", "enc s",
                "dec ms", "fit dB", "PSNR scaled @1/2/4/8 bpv", "PSNR unscaled @1/2/4/8 bpv");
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
                    Decoder dec(f);
                    srm_decoder_feed(dec.d, dec.info.head_size, f.data() + dec.info.head_size, dec.info.streams_size);
                    srm_mesh m;
                    srm_decoder_reconstruct(dec.d, &m);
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
            std::printf("%-22s %7zu %8zu %6zu %6zu %6.2f %7.2f %6.1f | %s | %s\n", name.c_str(), rep.input_faces,
                        rep.file_bytes, rep.base_bytes, rep.index_bytes, rep.seconds, dec_ms, rep.fit_psnr,
                        cols[0].c_str(), cols[1].c_str());
            std::fflush(stdout);
        } catch (const std::exception &e) {
            std::printf("%-22s error: %s\n", path.c_str(), e.what());
        }
    }
    std::printf("(bytes: whole container; PSNR: vertex positions against the full-rate mesh over its bounding-box\n"
                " diagonal; 'head': the rate is below header + base + index, nothing to choose)\n");
    return 0;
}
