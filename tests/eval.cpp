// eval.cpp - the paper's experiments on real meshes, with Draco and
// meshoptimizer beside srmesh on the same inputs: CSV files, plots and
// renders under build/eval/ (see --help; `make eval` runs it).
//
// Per mesh, into OUT/NAME/:
//   distortion.csv, fig8-distortion.png   the tables' distortion against the
//                                         one measured on decoded meshes (Fig. 8)
//   rate.csv, fig9-rate.png               PSNR over semi-regular vertices against
//                                         rate, scaled and unscaled (Fig. 9)
//   surface.csv, surface.png              surface distance to the input against
//                                         bytes: srmesh, Draco, meshoptimizer
//   transmission.csv, transmission-*.png  renders for a view and a light at 5, 10
//                                         and 20 % of the file (Figs. 11-13), the
//                                         20 % row alone, image PSNR against budget
// and OUT/summary.csv, OUT/summary.md with the headline figures of every mesh.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <map>
#include <mutex>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include <meshoptimizer.h>
#include <zlib.h>

#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "encoder/codec_internal.hpp"
#include "encoder/geometry.hpp"
#include "srmesh.h"
#include "srmesh_encoder.hpp"
#include "srmesh_render.hpp"
#include "client.hpp"

namespace {

const char kHelp[] =
    "usage: eval [options]\n"
    "\n"
    "Runs the evaluation on every mesh of a directory and writes CSV files, plots\n"
    "and renders (PNG) into OUT/NAME/ per mesh, and OUT/summary.csv and\n"
    "OUT/summary.md with the headline figures. Progress goes to stderr.\n"
    "\n"
    "  distortion model (paper Fig. 8): for view-independent and view+light\n"
    "    choices of chunks, sum_k G_k(r_k) from the tables against the weighted\n"
    "    squared vertex error of the decoded mesh, for a scaled (Eq. 6) and an\n"
    "    unscaled (ref. [9]) file; also the ref. [9] weights W^(L-l)\n"
    "  rate against PSNR (Fig. 9): scaled and unscaled, 0.25 to 16 bits per\n"
    "    input vertex and on to the whole file, counting the whole file or the\n"
    "    chunks alone; vertex PSNR against the file's full-rate mesh\n"
    "  end to end: RMS and Hausdorff surface distance to the input as PSNR over\n"
    "    its bounding-box diagonal against bytes, for srmesh, Draco single-rate\n"
    "    (edgebreaker, 6 to 16 bits) and a meshoptimizer LOD chain\n"
    "  transmission (Figs. 11-13): a front and a side view with a light, 5, 10\n"
    "    and 20 % of the file in chunks after the head, chosen uniformly, for\n"
    "    the view, and for view and light; renders and image PSNR\n"
    "\n"
    "options:\n"
    "  --meshes DIR     the meshes (default ../shared/meshes)\n"
    "  --out DIR        where to write (default build/eval)\n"
    "  --mesh NAME      only meshes whose file name contains NAME (repeatable)\n"
    "  --quick          meshes below 25,000 faces, fewer points, smaller renders\n"
    "  --jobs N         meshes evaluated at once (default 2)\n"
    "  --size PX        render cells of PX x PX pixels (default 320; quick 192)\n"
    "  --layer-ratio R  encode with this layer ratio (default: the encoder's)\n"
    "  --segment-trees N  encode with N trees a segment (default: the encoder's)\n"
    "  --base-faces N, --levels L, --fit-target DB, --grid-bits B, --reach N,\n"
    "  --creases keep|ignore|best  encode with these\n"
    "                   (default: the encoder's)\n"
    "  --help           this text\n";

// ---- small things -----------------------------------------------------------

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::mutex g_log_mutex;
double g_start = 0;

void progress(const std::string &mesh, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void progress(const std::string &mesh, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    std::lock_guard<std::mutex> lock(g_log_mutex);
    std::fprintf(stderr, "[%6.1f s] %-22s %s\n", now() - g_start, mesh.c_str(), msg);
}

void check(srm_error e, const char *what) {
    if (e != SRM_OK) throw srm::Error(std::string(what) + ": " + srm_error_string(e));
}

void make_dir(const std::string &path) {
    std::string p;
    for (size_t i = 0; i <= path.size(); ++i) {
        if (i == path.size() || path[i] == '/') {
            if (!p.empty()) mkdir(p.c_str(), 0755);
        }
        if (i < path.size()) p += path[i];
    }
}

// A sheet of grey renders is RGB with equal channels; stored grey it takes
// a third of the bytes.
srm::Image grey_if_equal(const srm::Image &img) {
    if (img.channels != 3) return img;
    srm::Image g(img.width, img.height, 1);
    for (size_t i = 0; i < g.pixels.size(); ++i) {
        const uint8_t *p = &img.pixels[3 * i];
        if (p[0] != p[1] || p[1] != p[2]) return img;
        g.pixels[i] = p[0];
    }
    return g;
}

struct Csv {
    std::FILE *f;
    explicit Csv(const std::string &path) : f(std::fopen(path.c_str(), "w")) {
        if (!f) throw srm::Error("cannot write " + path);
    }
    ~Csv() { std::fclose(f); }
    void row(const char *fmt, ...) __attribute__((format(printf, 2, 3))) {
        va_list ap;
        va_start(ap, fmt);
        std::vfprintf(f, fmt, ap);
        va_end(ap);
        std::fputc('\n', f);
    }
};

std::string num(double v, int digits = 2) {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char b[48];
    std::snprintf(b, sizeof b, "%.*f", digits, v);
    return b;
}

double psnr(double diag, double rms) { return rms > 0 ? 20 * std::log10(diag / rms) : INFINITY; }

// Piecewise-linear interpolation of y over log(x) on points sorted by x;
// NaN outside them.
double interp_log(const std::vector<std::pair<double, double>> &pts, double x) {
    for (size_t i = 1; i < pts.size(); ++i)
        if (x >= pts[i - 1].first && x <= pts[i].first) {
            const double a = std::log(pts[i - 1].first), b = std::log(pts[i].first);
            const double t = b > a ? (std::log(x) - a) / (b - a) : 0;
            return pts[i - 1].second + t * (pts[i].second - pts[i - 1].second);
        }
    return NAN;
}

// ---- the srmesh decoder over a container in memory ---------------------------

using Decoder = srm_test::Client;

srm::Mesh to_mesh(const srm_mesh &m) {
    srm::Mesh out;
    out.positions.assign(m.positions, m.positions + 3 * size_t(m.num_vertices));
    out.indices.assign(m.indices, m.indices + 3 * size_t(m.num_faces));
    return out;
}

// The level (1..L) each semi-regular vertex is added at, 0 for base
// vertices, from the base mesh's topology and the lattice's edge order.
std::vector<uint8_t> vertex_levels(const std::vector<uint8_t> &file, const srm_info &info) {
    srm_draco_info di;
    const uint8_t *base = file.data() + info.header_size;
    check(srm_draco_probe(base, info.base_size, &di), "base probe");
    std::vector<uint8_t> dws(srm_draco_workspace_size(&di));
    srm_draco_mesh dm;
    check(srm_draco_decode(base, info.base_size, dws.data(), dws.size(), &dm), "base decode");
    srm::BaseTopology bt;
    bt.build(std::vector<uint32_t>(dm.indices, dm.indices + 3 * size_t(dm.info.num_faces)), dm.info.num_points);
    const uint32_t L = info.levels, n = 1u << L;
    struct Ctx {
        std::vector<uint8_t> lv;
        uint8_t level;
    } ctx;
    ctx.lv.assign(srm_lattice_vertex_count(&bt.topo, n), 0);
    for (uint32_t l = 1; l <= L; ++l) {
        ctx.level = uint8_t(l);
        srm_for_each_edge(&bt.topo, n, 1u << (L - l + 1),
                          [](void *c, const srm_pt *, const srm_pt *, uint32_t vid) {
                              Ctx *x = static_cast<Ctx *>(c);
                              x->lv[vid] = x->level;
                          },
                          &ctx);
    }
    return ctx.lv;
}

// ---- peers --------------------------------------------------------------------

// Draco single-rate as its command-line encoder codes a mesh by default
// (compression level 7, i.e. speed 3: edgebreaker, libdraco's prediction),
// positions quantized to `bits`.
std::vector<uint8_t> draco_encode(const srm::Mesh &mesh, int bits) {
    draco::Mesh dm;
    const uint32_t n = uint32_t(mesh.num_vertices());
    dm.set_num_points(n);
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 3 * sizeof(float), 0);
    const int att = dm.AddAttribute(ga, true, n);
    for (uint32_t i = 0; i < n; ++i) dm.attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), &mesh.positions[3 * i]);
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
        draco::Mesh::Face face;
        for (int j = 0; j < 3; ++j) face[j] = draco::PointIndex(mesh.indices[3 * f + j]);
        dm.AddFace(face);
    }
    draco::Encoder enc;
    enc.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
    enc.SetSpeedOptions(3, 3);
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    draco::EncoderBuffer buf;
    const draco::Status s = enc.EncodeMeshToBuffer(dm, &buf);
    if (!s.ok()) throw srm::Error("libdraco: " + s.error_msg_string());
    return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

srm::Mesh draco_decode(const std::vector<uint8_t> &stream) {
    draco::DecoderBuffer buf;
    buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
    draco::Decoder dec;
    auto res = dec.DecodeMeshFromBuffer(&buf);
    if (!res.ok()) throw srm::Error("libdraco cannot decode: " + res.status().error_msg_string());
    const draco::Mesh &dm = *res.value();
    const draco::PointAttribute *pa = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    srm::Mesh m;
    m.positions.resize(3 * size_t(dm.num_points()));
    for (draco::PointIndex p(0); p < dm.num_points(); ++p) pa->GetMappedValue(p, &m.positions[3 * p.value()]);
    for (draco::FaceIndex f(0); f < dm.num_faces(); ++f)
        for (int j = 0; j < 3; ++j) m.indices.push_back(dm.face(f)[j].value());
    return m;
}

size_t deflated_size(const std::vector<uint8_t> &b) {
    uLongf n = compressBound(uLong(b.size()));
    std::vector<Bytef> out(n);
    if (compress2(out.data(), &n, b.data(), uLong(b.size()), 9) != Z_OK) throw srm::Error("zlib failed");
    return size_t(n);
}

// A meshoptimizer LOD chain: levels simplified from the input to a share of
// its faces (coarsest first, the last the input itself), one vertex buffer
// in the order the levels first use the vertices, so that level k needs the
// vertices of the levels before it plus its own; positions quantized to
// `bits` per axis over the largest extent (16-bit words, a fourth word 0),
// each level's new vertices coded with meshopt_encodeVertexBuffer and its
// triangles (vertex-cache order) with meshopt_encodeIndexBuffer. The bytes of
// a level count every buffer up to it; "deflate" compresses each buffer with
// zlib level 9, as a server would with gzip.
struct ChainLevel {
    double share = 0;
    size_t faces = 0, bytes = 0, bytes_deflate = 0;
    srm::Mesh mesh;
};

std::vector<ChainLevel> meshopt_chain(const srm::Mesh &in, const std::vector<double> &shares, int bits) {
    const size_t V = in.num_vertices(), I = in.indices.size();
    std::vector<std::vector<uint32_t>> lods;
    for (double s : shares) {
        std::vector<uint32_t> lod;
        if (s >= 1) {
            lod = in.indices;
        } else {
            lod.resize(I);
            const size_t target = std::max<size_t>(3, size_t(double(I / 3) * s) * 3);
            lod.resize(meshopt_simplify(lod.data(), in.indices.data(), I, in.positions.data(), V, 12, target, 1.0f, 0, nullptr));
        }
        meshopt_optimizeVertexCache(lod.data(), lod.data(), lod.size(), V);
        lods.push_back(std::move(lod));
    }
    std::vector<uint32_t> all;
    for (const auto &l : lods) all.insert(all.end(), l.begin(), l.end());
    std::vector<uint32_t> remap(V);
    meshopt_optimizeVertexFetchRemap(remap.data(), all.data(), all.size(), V);
    // Quantize.
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < V; ++i)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], in.positions[3 * i + c]);
            hi[c] = std::max(hi[c], in.positions[3 * i + c]);
        }
    const double extent = std::max({double(hi[0] - lo[0]), double(hi[1] - lo[1]), double(hi[2] - lo[2]), 1e-30});
    const double qmax = double((1u << bits) - 1);
    std::vector<uint16_t> q(4 * V, 0);
    size_t used = 0;
    for (size_t i = 0; i < V; ++i) {
        if (remap[i] == ~0u) continue;
        used = std::max<size_t>(used, remap[i] + 1);
        for (int c = 0; c < 3; ++c)
            q[4 * remap[i] + c] = uint16_t(std::lround((in.positions[3 * i + c] - lo[c]) / extent * qmax));
    }
    std::vector<ChainLevel> out;
    size_t first = 0, cum = 0, cum_z = 0;
    for (size_t k = 0; k < lods.size(); ++k) {
        std::vector<uint32_t> idx(lods[k].size());
        size_t last = first;
        for (size_t i = 0; i < idx.size(); ++i) {
            idx[i] = remap[lods[k][i]];
            last = std::max<size_t>(last, idx[i] + 1);
        }
        const size_t nv = last - first;
        std::vector<uint8_t> vb(meshopt_encodeVertexBufferBound(nv, 8));
        vb.resize(meshopt_encodeVertexBuffer(vb.data(), vb.size(), q.data() + 4 * first, nv, 8));
        std::vector<uint8_t> ib(meshopt_encodeIndexBufferBound(idx.size(), last));
        ib.resize(meshopt_encodeIndexBuffer(ib.data(), ib.size(), idx.data(), idx.size()));
        // Decode to be sure of the round trip.
        std::vector<uint16_t> qv(4 * nv);
        std::vector<uint32_t> di(idx.size());
        if (meshopt_decodeVertexBuffer(qv.data(), nv, 8, vb.data(), vb.size()) != 0 ||
            !std::equal(qv.begin(), qv.end(), q.begin() + 4 * first))
            throw srm::Error("meshoptimizer vertex round trip failed");
        if (meshopt_decodeIndexBuffer(di.data(), di.size(), 4, ib.data(), ib.size()) != 0)
            throw srm::Error("meshoptimizer index decode failed");
        // The index codec may rotate a triangle's corners (winding kept).
        for (size_t t = 0; t < idx.size(); t += 3) {
            bool same = false;
            for (int r = 0; r < 3; ++r)
                same |= di[t] == idx[t + r] && di[t + 1] == idx[t + (r + 1) % 3] && di[t + 2] == idx[t + (r + 2) % 3];
            if (!same) throw srm::Error("meshoptimizer index round trip differs");
        }
        cum += vb.size() + ib.size();
        cum_z += deflated_size(vb) + deflated_size(ib);
        ChainLevel c;
        c.share = shares[k];
        c.faces = idx.size() / 3;
        c.bytes = cum;
        c.bytes_deflate = cum_z;
        c.mesh.indices = idx;
        c.mesh.positions.resize(3 * last);
        for (size_t i = 0; i < last; ++i)
            for (int a = 0; a < 3; ++a) c.mesh.positions[3 * i + a] = float(lo[a] + q[4 * i + a] / qmax * extent);
        out.push_back(std::move(c));
        first = std::max(first, last);
    }
    (void)used;
    return out;
}

// ---- the evaluation of one mesh -------------------------------------------------

struct Options {
    std::string meshes = "../shared/meshes", out = "build/eval";
    std::vector<std::string> filters;
    bool quick = false;
    int jobs = 2, size = 0;
    double layer_ratio = 0;     // 0: the encoder's default
    int segment_trees = 0;      // 0: the encoder's default
    int base_faces = 0, levels = 0;  // 0: the encoder's default
    double fit_target = 0;           // 0: the encoder's default
    int grid_bits = 0;               // 0: the encoder's default
    int base_bits = 0;               // 0: the encoder's default
    int reach = -1;                  // -1: the encoder's default
    std::string creases;             // empty: the encoder's default
};

// Headline figures of one mesh.
struct Summary {
    std::string name, error;
    size_t faces = 0, vertices = 0, file_bytes = 0, head_bytes = 0;
    uint32_t levels = 0;
    double fit_psnr = NAN, encode_s = NAN;
    // Fig. 9: PSNR gain of scaling (dB), whole file and chunks alone, at 1, 2, 4 bpv.
    double gain_total[3] = {NAN, NAN, NAN}, gain_chunks[3] = {NAN, NAN, NAN};
    // Fig. 8: mean |10 log10(model / measured)| over the uniform choices, dB.
    double model_err_eq6[2] = {NAN, NAN}, model_err_ref9[2] = {NAN, NAN};  // [scaled, unscaled]
    // End to end (RMS surface PSNR).
    double draco_best = NAN, srm_best = NAN, meshopt_best = NAN;
    size_t draco_best_bytes = 0;
    double srm_match_bytes = NAN;            // bytes where srmesh first reaches draco_best
    double draco_at_srm_best = NAN;          // bytes Draco needs for srm_best
    double beats_from = NAN, beats_to = NAN;  // bytes where srmesh is above the Draco curve
    double beats_mo_from = NAN, beats_mo_to = NAN;  // ... above the meshoptimizer chain
    // The head and the index.
    size_t index_bytes = 0, layers = 0, segments = 0;
    // RMS surface PSNR of srmesh (view-independent choice) minus the best
    // single peer file within the budget, at kBpv; and of the file's prefix
    // of that length minus the choice.
    double margin[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN}, srm_at[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    double peer_at[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN}, prefix_gap = NAN;
    // The least of those margins over every budget measured from 1 to 8 bpv
    // (sqrt 2 apart: the rates between kBpv's too), and its budget in bpv.
    double worst_margin = NAN, worst_at = NAN;
    // The peers one by one at kBpv: the best Draco file within the budget,
    // the meshoptimizer chain's deepest level within it (deflated), the best
    // single meshoptimizer LOD within it (with or without deflate).
    double draco_at[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN}, chain_at[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    double lod_at[7] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
    // Byte ranges of a view + light refinement (front view) at 10 and 30 %
    // of the file: chunk ranges and index parts.
    size_t ranges[2] = {0, 0}, range_parts[2] = {0, 0};
    // Transmission: image PSNR, [front, side] x [5, 10, 20 %] x [uniform, view, view+light].
    double image_psnr[2][3][3];
    double seconds = 0;
};

struct View {
    const char *name;
    float view[3], light[3];
};
const View kViews[2] = {{"front", {0, 0, 1}, {1, 1, 1}}, {"side", {1, 0, 0}, {1, 1, -1}}};
const double kTxShares[3] = {0.05, 0.10, 0.20};
const double kBpv[7] = {0.25, 0.5, 1, 2, 4, 8, 16};
const char *kModeNames[3] = {"uniform", "view", "view+light"};

srm_view make_view(const View &v, int mode) {
    srm_view s{};
    s.mode = srm_mode(mode);
    for (int c = 0; c < 3; ++c) {
        s.view[c] = v.view[c];
        s.light[c] = v.light[c];
    }
    s.lambda = 0.5f;  // material all zero: the paper's values
    return s;
}

std::string label_bytes(double b) {
    char s[32];
    if (b >= 1e6) std::snprintf(s, sizeof s, "%.1f MB", b / 1e6);
    else if (b >= 1e3) std::snprintf(s, sizeof s, "%.1f KB", b / 1e3);
    else std::snprintf(s, sizeof s, "%.0f B", b);
    return s;
}

// Volume enclosed by the faces (positive when they wind outward); for an
// open mesh, that of the surface closed by the origin.
double signed_volume(const srm::Mesh &m) {
    double v = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const float *a = &m.positions[3 * size_t(m.indices[3 * f])], *b = &m.positions[3 * size_t(m.indices[3 * f + 1])],
                    *c = &m.positions[3 * size_t(m.indices[3 * f + 2])];
        v += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) - double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
             double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
    }
    return v / 6;
}

struct Encoded {
    std::vector<uint8_t> file;
    srm::EncodeReport report;
    srm_info info{};
};

Summary evaluate(const std::string &path, const Options &opt) {
    Summary S;
    for (auto &a : S.image_psnr)
        for (auto &b : a)
            for (double &c : b) c = NAN;
    const double t_start = now();
    std::string name = path.substr(path.find_last_of('/') + 1);
    S.name = name;
    const std::string dir = opt.out + "/" + name;
    make_dir(dir);
    srm::Mesh input = srm::load_mesh(path);
    // The view and light models and the renderer take normals as the faces'
    // winding gives them; a mesh stored inside out (horse.ply is) would be
    // lit from behind and refined on its hidden side. Such inputs are turned
    // outward here (the encoder keeps the winding it is given).
    if (signed_volume(input) < 0) {
        for (size_t f = 0; f < input.num_faces(); ++f) std::swap(input.indices[3 * f + 1], input.indices[3 * f + 2]);
        progress(name, "note: stored inside out (negative volume); faces turned outward before encoding");
    }
    // Peers code the welded input (no unused or duplicate vertices); every
    // distance is measured to the cleaned input, as compare_surfaces does.
    const srm::Mesh welded = srm::weld(input);
    const srm::Mesh reference = srm::clean(input, nullptr);
    const size_t samples = opt.quick ? 50000 : 200000;

    // ---- encode, scaled and unscaled
    Encoded enc[2];  // 0 scaled, 1 unscaled
    for (int u = 0; u < 2; ++u) {
        srm::EncodeOptions o;
        o.layer_ratio = opt.layer_ratio;
        o.segment_trees = opt.segment_trees;
        o.base_faces = opt.base_faces;
        o.levels = opt.levels;
        if (opt.fit_target > 0) o.fit_target_db = opt.fit_target;
        if (opt.grid_bits > 0) o.grid_bits = opt.grid_bits;
        if (opt.base_bits > 0) o.base_bits = opt.base_bits;
        if (opt.reach >= 0) o.reach_passes = opt.reach;
        if (opt.creases == "keep") o.creases = srm::EncodeOptions::Creases::keep;
        if (opt.creases == "ignore") o.creases = srm::EncodeOptions::Creases::ignore;
        o.scaled = u == 0;
        // Fig. 9 compares the same mesh coded both ways: the unscaled file
        // takes the scaled one's base, levels and creases.
        if (u == 1 && opt.levels == 0) {
            o.levels = int(enc[0].report.levels);
            o.base_faces = int(enc[0].report.base_faces);
        }
        if (u == 1)
            o.creases = enc[0].report.crease_edges > 0 ? srm::EncodeOptions::Creases::keep
                                                        : srm::EncodeOptions::Creases::ignore;
        const double t0 = now();
        enc[u].file = srm::encode(input, o, &enc[u].report);
        enc[u].report.seconds = now() - t0;
        check(srm_read_header(enc[u].file.data(), enc[u].file.size(), &enc[u].info), "header");
        srm::write_file(dir + (u ? "/unscaled.srm" : "/scaled.srm"), enc[u].file);
        progress(name, "encoded %s: %zu bytes, %u levels, %.1f s", u ? "unscaled" : "scaled", enc[u].file.size(),
                 enc[u].info.levels, enc[u].report.seconds);
    }
    const srm::EncodeReport &rep = enc[0].report;
    S.faces = rep.input_faces;
    S.vertices = rep.input_vertices;
    S.file_bytes = enc[0].file.size();
    S.head_bytes = size_t(enc[0].info.head_size);
    S.index_bytes = enc[0].report.index_bytes;
    S.layers = enc[0].info.layers;
    S.segments = enc[0].info.num_segments;
    S.levels = enc[0].info.levels;
    S.fit_psnr = rep.fit_psnr;
    S.encode_s = rep.seconds;
    const double nv_in = double(rep.input_vertices);

    // Full-rate meshes; both files code the same fitted mesh.
    std::vector<int32_t> full_grid[2];
    std::vector<float> full_pos[2];
    srm::Mesh full_mesh;
    double full_diag = 0;
    for (int u = 0; u < 2; ++u) {
        Decoder d(enc[u].file, enc[u].info.levels);
        d.feed_all();
        const srm_mesh m = d.reconstruct();
        full_grid[u].assign(m.grid_positions, m.grid_positions + 3 * size_t(m.num_vertices));
        full_pos[u].assign(m.positions, m.positions + 3 * size_t(m.num_vertices));
        if (u == 0) {
            full_mesh = to_mesh(m);
            full_diag = srm::bbox_diagonal(full_mesh);
        }
    }
    // Fig. 9 measures each file against its own full-rate mesh; the two
    // differ only by how the wavelets were quantized (scaled or not).
    auto vertex_psnr = [&](const float *p, int u) {
        const std::vector<float> &ref = full_pos[u];
        double se = 0;
        for (size_t i = 0; i < ref.size(); ++i) se += (double(p[i]) - ref[i]) * (double(p[i]) - ref[i]);
        return psnr(full_diag, std::sqrt(se / double(ref.size() / 3)));
    };
    if (full_pos[0].size() != full_pos[1].size()) throw srm::Error("the scaled and unscaled files have different meshes");
    const double full_apart = vertex_psnr(full_pos[1].data(), 0);
    progress(name, "full-rate meshes of the scaled and unscaled files: %.1f dB apart", full_apart);

    // ---- Fig. 8: distortion model against measured
    {
        Csv csv(dir + "/distortion.csv");
        csv.row("file,choice,chunk_bytes,total_bytes,bpv,measured,tables_eq6,wavelets_eq6,wavelets_ref9,wavelets_unweighted,"
                "norm_measured,norm_tables_eq6,norm_wavelets_ref9");
        const std::vector<double> shares = opt.quick ? std::vector<double>{0, 0.005, 0.02, 0.05, 0.1, 0.2, 0.4, 0.7, 1}
                                                     : std::vector<double>{0, 0.0025, 0.005, 0.01, 0.02, 0.04, 0.07, 0.1, 0.15,
                                                                           0.2, 0.3, 0.4, 0.55, 0.7, 0.85, 1};
        srm::Image panels[2];
        for (int u = 0; u < 2; ++u) {
            const Encoded &e = enc[u];
            const uint32_t L = e.info.levels;
            const std::vector<uint8_t> lv = vertex_levels(e.file, e.info);
            std::vector<int32_t> wfull(3 * lv.size(), 0), w(3 * lv.size(), 0);
            {
                Decoder full(e.file, L);
                full.feed_all();
                check(srm_decoder_wavelets(full.d, wfull.data()), "wavelets");
            }
            const double W9 = 2.5 + 9.0 / 256.0;  // Eq. 3 with the butterfly's w = 1/16
            struct Row {
                double bpv, measured, tables, eq6, ref9, plain;
            };
            std::vector<Row> rows;
            double base[1] = {0};
            for (int choice = 0; choice < 2; ++choice)
                for (double s : shares) {
                    Decoder d(e.file, L);
                    const srm_view v = make_view(kViews[0], SRM_MODE_VIEW_LIGHT);
                    const uint64_t spent = d.spend(uint64_t(s * double((e.info.file_size - e.info.head_size))), choice ? &v : nullptr);
                    const srm_mesh m = d.reconstruct();
                    check(srm_decoder_wavelets(d.d, w.data()), "wavelets");
                    double measured = 0, el[SRM_MAX_LEVELS + 1] = {0};
                    for (size_t i = 0; i < lv.size(); ++i)
                        for (int c = 0; c < 3; ++c) {
                            const double dv = double(m.grid_positions[3 * i + c]) - full_grid[u][3 * i + c];
                            measured += dv * dv;
                            if (lv[i]) {
                                const double dw = double(w[3 * i + c]) - wfull[3 * i + c];
                                el[lv[i]] += dw * dw;
                            }
                        }
                    double eq6 = 0, ref9 = 0, plain = 0;
                    for (uint32_t l = 1; l <= L; ++l) {
                        eq6 += el[l] * double(srm_weight6(l, L)) / 6.0;
                        ref9 += el[l] * std::pow(W9, double(L - l));
                        plain += el[l];
                    }
                    // The tables' distortion of what is held: every part is
                    // fed first (chunks aside), since a segment's G0 comes
                    // with the part of its first chunk.
                    d.feed_parts();
                    const double tables = d.table_distortion();
                    const double total = double(e.info.head_size + spent);
                    if (choice == 0 && s == 0) base[0] = measured;
                    // Normalized by the measured distortion of the base mesh
                    // alone, so that a model's offset shows as well as its shape.
                    auto norm = [&](double a) { return base[0] > 0 ? a / base[0] : NAN; };
                    csv.row("%s,%s,%llu,%.0f,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g", u ? "unscaled" : "scaled",
                            choice ? "view+light front" : "uniform", (unsigned long long)spent, total, 8 * total / nv_in,
                            measured, tables, eq6, ref9, plain, norm(measured), norm(tables), norm(ref9));
                    if (choice == 0) rows.push_back({8 * total / nv_in, measured, tables, eq6, ref9, plain});
                }
            // Mean model error in dB over the choices with a distortion left.
            double err6 = 0, err9 = 0;
            int n = 0;
            for (const Row &r : rows)
                if (r.measured > 0 && r.tables > 0 && r.ref9 > 0) {
                    err6 += std::abs(10 * std::log10(r.tables / r.measured));
                    err9 += std::abs(10 * std::log10(r.ref9 / r.measured));
                    ++n;
                }
            S.model_err_eq6[u] = n ? err6 / n : NAN;
            S.model_err_ref9[u] = n ? err9 / n : NAN;
            // Plot: normalized distortion (dB) against rate; the paper's Fig. 8.
            srm::Series sm{"measured", {}, {}}, s6{"tables (Eq. 6)", {}, {}}, s9{"ref. [9] weights", {}, {}};
            for (const Row &r : rows) {
                if (!(r.measured > 0)) continue;
                sm.x.push_back(r.bpv);
                sm.y.push_back(10 * std::log10(r.measured / base[0]));
                s6.x.push_back(r.bpv);
                s6.y.push_back(10 * std::log10(r.tables / base[0]));
                s9.x.push_back(r.bpv);
                s9.y.push_back(10 * std::log10(r.ref9 / base[0]));
            }
            srm::PlotOptions po;
            po.width = 640;
            po.height = 420;
            po.log_x = true;
            po.title = name + ", " + (u ? "unscaled" : "scaled (Eq. 6)") + " file";
            po.x_label = "bits per input vertex (whole file)";
            po.y_label = "D / measured D of base (dB)";
            panels[u] = srm::plot({sm, s6, s9}, po);
        }
        srm::SheetOptions so;
        so.gap = 4;
        srm::write_png(dir + "/fig8-distortion.png", srm::contact_sheet({panels[0], panels[1]}, {}, so));
        progress(name, "distortion model: tables off by %.2f / %.2f dB (scaled / unscaled), ref. [9] weights by %.2f / %.2f",
                 S.model_err_eq6[0], S.model_err_eq6[1], S.model_err_ref9[0], S.model_err_ref9[1]);
    }

    // ---- Fig. 9: rate against PSNR
    {
        Csv csv(dir + "/rate.csv");
        csv.row("file,counted,bpv,budget_bytes,bytes_used,psnr_db");
        // 0.25 to 16 bits per vertex, then on to the whole file where it is
        // larger (small meshes).
        std::vector<double> bpvs = {0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 12, 16};
        const double file_bpv = 8.0 * double(std::max(enc[0].file.size(), enc[1].file.size())) / nv_in;
        for (double b = 24; b < file_bpv * 1.5; b *= 1.5) bpvs.push_back(std::round(b));
        srm::Series series[2][2];
        for (int u = 0; u < 2; ++u)
            for (int counted = 0; counted < 2; ++counted) {
                series[counted][u].name = u ? "unscaled" : "scaled (Eq. 6)";
                const Encoded &e = enc[u];
                for (double bpv : bpvs) {
                    const uint64_t budget = uint64_t(bpv * nv_in / 8.0);
                    double db = NAN;
                    uint64_t used = 0;
                    // counted 0: the whole file (head included); 1: chunks alone.
                    const uint64_t head = counted == 0 ? e.info.head_size : 0;
                    if (budget >= head) {
                        Decoder d(e.file, e.info.levels);
                        used = head + d.spend(budget - head, nullptr);
                        db = vertex_psnr(d.reconstruct().positions, u);
                        if (std::isinf(db)) db = NAN;  // the full rate: off the plot
                    }
                    csv.row("%s,%s,%.2f,%llu,%llu,%s", u ? "unscaled" : "scaled", counted ? "chunks" : "file", bpv,
                            (unsigned long long)budget, (unsigned long long)used, num(db, 3).c_str());
                    series[counted][u].x.push_back(bpv);
                    series[counted][u].y.push_back(db);
                    for (int r = 0; r < 3; ++r)
                        if (bpv == (r == 0 ? 1 : r == 1 ? 2 : 4)) {
                            double *g = counted ? &S.gain_chunks[r] : &S.gain_total[r];
                            if (u == 0) *g = db;
                            else *g = *g - db;
                        }
                }
            }
        srm::Image panels[2];
        for (int counted = 0; counted < 2; ++counted) {
            srm::PlotOptions po;
            po.width = 640;
            po.height = 420;
            po.log_x = true;
            po.title = name + (counted ? ": chunks alone (head not counted)" : ": whole file counted");
            po.x_label = "bits per input vertex";
            po.y_label = "PSNR (dB), vertices";
            panels[counted] = srm::plot({series[counted][0], series[counted][1]}, po);
        }
        srm::SheetOptions so;
        so.gap = 4;
        srm::write_png(dir + "/fig9-rate.png", srm::contact_sheet({panels[0], panels[1]}, {}, so));
        progress(name, "rate: scaling gains %s / %s / %s dB at 1 / 2 / 4 bpv (chunks alone: %s / %s / %s)",
                 num(S.gain_total[0]).c_str(), num(S.gain_total[1]).c_str(), num(S.gain_total[2]).c_str(),
                 num(S.gain_chunks[0]).c_str(), num(S.gain_chunks[1]).c_str(), num(S.gain_chunks[2]).c_str());
    }

    // ---- end to end: surface distance to the input against bytes
    {
        Csv csv(dir + "/surface.csv");
        csv.row("codec,setting,faces,bytes,bpv,rms,hausdorff,psnr_rms_db,psnr_hausdorff_db");
        auto measure = [&](const srm::Mesh &m) { return srm::surface_distance(reference, m, samples, 1); };
        std::vector<std::pair<double, double>> srm_rms, srm_h, dr_rms, dr_h, mo_rms, mo_h, moz_rms, moz_h;
        // srmesh from the head to the whole file, at budgets in bits per
        // input vertex (sqrt 2 apart): view-independent choices made as a
        // client makes them (index parts included), and the file's prefixes
        // of the same lengths (a plain download).
        std::vector<std::pair<double, double>> pre_rms, pre_h;
        std::map<double, double> choice_at;  // bpv -> RMS PSNR
        std::vector<double> budgets;
        const double file_bytes = double(enc[0].file.size()), head_bytes = double(enc[0].info.head_size);
        for (double b = 0.25; b * nv_in / 8 < file_bytes; b *= opt.quick ? 2.0 : std::sqrt(2.0))
            if (b * nv_in / 8 >= head_bytes) budgets.push_back(b);
        for (double b : kBpv)
            if (b * nv_in / 8 >= head_bytes && b * nv_in / 8 < file_bytes) budgets.push_back(b);
        budgets.push_back(8 * file_bytes / nv_in);
        std::sort(budgets.begin(), budgets.end());
        budgets.erase(std::unique(budgets.begin(), budgets.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                      budgets.end());
        for (double b : budgets) {
            const uint64_t total = std::min<uint64_t>(uint64_t(b * nv_in / 8), enc[0].file.size());
            for (int prefix = 0; prefix < 2; ++prefix) {
                Decoder d(enc[0].file, enc[0].info.levels);
                const double bytes = prefix ? double(d.feed_prefix(total)) : head_bytes + double(d.spend(total - enc[0].info.head_size, nullptr, nullptr, true));
                const srm::Mesh m = to_mesh(d.reconstruct());
                const srm::SurfaceDistance sd = measure(m);
                csv.row("%s,%.3f bpv budget,%zu,%.0f,%.3f,%.6g,%.6g,%.3f,%.3f", prefix ? "srmesh-prefix" : "srmesh", b,
                        m.num_faces(), bytes, 8 * bytes / nv_in, sd.rms, sd.hausdorff, sd.psnr_rms, sd.psnr_hausdorff);
                (prefix ? pre_rms : srm_rms).push_back({double(total), sd.psnr_rms});
                (prefix ? pre_h : srm_h).push_back({double(total), sd.psnr_hausdorff});
                if (prefix == 0) choice_at[b] = sd.psnr_rms;
                else if (std::isfinite(sd.psnr_rms) && std::isfinite(choice_at[b])) {
                    const double gap = choice_at[b] - sd.psnr_rms;
                    S.prefix_gap = std::isnan(S.prefix_gap) ? gap : std::max(S.prefix_gap, gap);
                }
            }
        }
        for (int k = 0; k < 7; ++k) {
            auto it = choice_at.find(kBpv[k]);
            if (it != choice_at.end()) S.srm_at[k] = it->second;
            else if (kBpv[k] * nv_in / 8 >= file_bytes) S.srm_at[k] = choice_at.rbegin()->second;  // the whole file fits
        }
        progress(name, "surface: srmesh done");
        for (int bits = 6; bits <= 16; ++bits) {
            const std::vector<uint8_t> stream = draco_encode(welded, bits);
            const srm::Mesh m = draco_decode(stream);
            const srm::SurfaceDistance sd = measure(m);
            const double bytes = double(stream.size());
            csv.row("draco,%d bits,%zu,%.0f,%.3f,%.6g,%.6g,%.3f,%.3f", bits, m.num_faces(), bytes, 8 * bytes / nv_in, sd.rms,
                    sd.hausdorff, sd.psnr_rms, sd.psnr_hausdorff);
            dr_rms.push_back({bytes, sd.psnr_rms});
            dr_h.push_back({bytes, sd.psnr_hausdorff});
        }
        progress(name, "surface: draco done");
        std::vector<double> chain_shares;
        for (double s = 1.0 / 256; s < 1; s *= 2)
            if (s * double(welded.num_faces()) >= 16) chain_shares.push_back(s);
        chain_shares.push_back(1);
        for (const ChainLevel &c : meshopt_chain(welded, chain_shares, 14)) {
            const srm::SurfaceDistance sd = measure(c.mesh);
            csv.row("meshopt,%.4f of faces,%zu,%zu,%.3f,%.6g,%.6g,%.3f,%.3f", c.share, c.faces, c.bytes, 8 * double(c.bytes) / nv_in,
                    sd.rms, sd.hausdorff, sd.psnr_rms, sd.psnr_hausdorff);
            csv.row("meshopt+deflate,%.4f of faces,%zu,%zu,%.3f,%.6g,%.6g,%.3f,%.3f", c.share, c.faces, c.bytes_deflate,
                    8 * double(c.bytes_deflate) / nv_in, sd.rms, sd.hausdorff, sd.psnr_rms, sd.psnr_hausdorff);
            mo_rms.push_back({double(c.bytes), sd.psnr_rms});
            mo_h.push_back({double(c.bytes), sd.psnr_hausdorff});
            moz_rms.push_back({double(c.bytes_deflate), sd.psnr_rms});
            moz_h.push_back({double(c.bytes_deflate), sd.psnr_hausdorff});
        }
        // Single meshoptimizer LODs (each file alone, 10 to 14 bits), also
        // with deflate: with Draco's files, the peers a budget is judged by.
        std::vector<std::pair<double, double>> single, lods;  // bytes, RMS PSNR of every single peer file
        for (const auto &p : dr_rms) single.push_back(p);
        for (int bits : {10, 12, 14})
            for (double sh : chain_shares) {
                const std::vector<ChainLevel> one = meshopt_chain(welded, {sh}, bits);
                const srm::SurfaceDistance sd = measure(one[0].mesh);
                csv.row("meshopt-lod,%.4f of faces %d bits,%zu,%zu,%.3f,%.6g,%.6g,%.3f,%.3f", sh, bits, one[0].faces, one[0].bytes,
                        8 * double(one[0].bytes) / nv_in, sd.rms, sd.hausdorff, sd.psnr_rms, sd.psnr_hausdorff);
                csv.row("meshopt-lod+deflate,%.4f of faces %d bits,%zu,%zu,%.3f,%.6g,%.6g,%.3f,%.3f", sh, bits, one[0].faces,
                        one[0].bytes_deflate, 8 * double(one[0].bytes_deflate) / nv_in, sd.rms, sd.hausdorff, sd.psnr_rms,
                        sd.psnr_hausdorff);
                single.push_back({double(one[0].bytes), sd.psnr_rms});
                single.push_back({double(one[0].bytes_deflate), sd.psnr_rms});
                lods.push_back({double(one[0].bytes), sd.psnr_rms});
                lods.push_back({double(one[0].bytes_deflate), sd.psnr_rms});
            }
        auto best_within = [](const std::vector<std::pair<double, double>> &pts, double budget) {
            double b = NAN;
            for (const auto &p : pts)
                if (p.first <= budget) b = std::isnan(b) ? p.second : std::max(b, p.second);
            return b;
        };
        for (int k = 0; k < 7; ++k) {
            const double budget = kBpv[k] * nv_in / 8;
            S.draco_at[k] = best_within(dr_rms, budget);
            S.chain_at[k] = std::max(best_within(mo_rms, budget), best_within(moz_rms, budget));
            if (std::isnan(S.chain_at[k])) S.chain_at[k] = best_within(moz_rms, budget);
            S.lod_at[k] = best_within(lods, budget);
        }
        for (int k = 0; k < 7; ++k) {
            const double budget = kBpv[k] * nv_in / 8;
            for (const auto &p : single)
                if (p.first <= budget) S.peer_at[k] = std::isnan(S.peer_at[k]) ? p.second : std::max(S.peer_at[k], p.second);
            S.margin[k] = S.srm_at[k] - S.peer_at[k];
        }
        for (const auto &c : choice_at) {
            if (c.first < 1 - 1e-9 || c.first > 8 + 1e-9) continue;
            double peer = NAN;
            for (const auto &p : single)
                if (p.first <= c.first * nv_in / 8) peer = std::isnan(peer) ? p.second : std::max(peer, p.second);
            if (std::isnan(peer) || !std::isfinite(c.second)) continue;
            if (std::isnan(S.worst_margin) || c.second - peer < S.worst_margin) {
                S.worst_margin = c.second - peer;
                S.worst_at = c.first;
            }
        }
        // What a view + light refinement asks for: chunk ranges (adjacent
        // ones merged) and index parts, at 10 and 30 % of the file.
        for (int k = 0; k < 2; ++k) {
            Decoder d(enc[0].file, enc[0].info.levels);
            const srm_view v = make_view(kViews[0], SRM_MODE_VIEW_LIGHT);
            const double total = (k ? 0.3 : 0.1) * file_bytes;
            if (total <= head_bytes) continue;
            d.spend(uint64_t(total - head_bytes), &v);
            S.ranges[k] = d.last_ranges.size();
            S.range_parts[k] = d.last_parts;
        }
        progress(name, "surface: meshoptimizer done");
        auto series = [](const char *n, const std::vector<std::pair<double, double>> &p) {
            srm::Series s{n, {}, {}};
            for (const auto &q : p) {
                s.x.push_back(q.first);
                s.y.push_back(std::isinf(q.second) ? NAN : q.second);
            }
            return s;
        };
        srm::Image panels[2];
        for (int h = 0; h < 2; ++h) {
            srm::PlotOptions po;
            po.width = 640;
            po.height = 420;
            po.log_x = true;
            po.title = name + (h ? ": Hausdorff distance to the input" : ": RMS distance to the input");
            po.x_label = "bytes";
            po.y_label = h ? "PSNR (dB), Hausdorff" : "PSNR (dB), RMS";
            panels[h] = srm::plot({series("srmesh", h ? srm_h : srm_rms), series("srmesh, file prefix", h ? pre_h : pre_rms),
                                   series("Draco 6-16 bits", h ? dr_h : dr_rms),
                                   series("meshopt chain", h ? mo_h : mo_rms), series("meshopt+deflate", h ? moz_h : moz_rms)},
                                  po);
        }
        srm::SheetOptions so;
        so.gap = 4;
        srm::write_png(dir + "/surface.png", srm::contact_sheet({panels[0], panels[1]}, {}, so));
        // Headlines: Draco's best quality, where srmesh reaches it, where
        // srmesh is above the Draco curve (at equal bytes, within Draco's span).
        size_t bi = 0;
        for (size_t i = 0; i < dr_rms.size(); ++i)
            if (dr_rms[i].second > dr_rms[bi].second) bi = i;
        S.draco_best = dr_rms[bi].second;
        S.draco_best_bytes = size_t(dr_rms[bi].first);
        for (const auto &p : srm_rms) {
            S.srm_best = std::isnan(S.srm_best) ? p.second : std::max(S.srm_best, p.second);
            if (std::isnan(S.srm_match_bytes) && p.second >= S.draco_best) S.srm_match_bytes = p.first;
        }
        for (const auto &p : mo_rms) S.meshopt_best = std::isnan(S.meshopt_best) ? p.second : std::max(S.meshopt_best, p.second);
        // Both curves interpolated (over log bytes) where both are measured:
        // the first and last byte counts where srmesh is above the peer.
        std::vector<std::pair<double, double>> dr_sorted = dr_rms, srm_sorted;
        std::sort(dr_sorted.begin(), dr_sorted.end());
        for (const auto &p : srm_rms)
            if (!std::isinf(p.second)) srm_sorted.push_back(p);
        std::sort(srm_sorted.begin(), srm_sorted.end());
        auto above = [&](std::vector<std::pair<double, double>> peer, double *from, double *to) {
            for (auto &p : peer)
                if (std::isinf(p.second)) p.second = 1e9;
            std::sort(peer.begin(), peer.end());
            if (srm_sorted.empty() || peer.empty()) return;
            const double lo = std::max(peer.front().first, srm_sorted.front().first);
            const double hi = std::min(peer.back().first, srm_sorted.back().first);
            for (int i = 0; i <= 400 && lo <= hi; ++i) {
                const double b = lo * std::pow(hi / lo, i / 400.0);
                if (interp_log(srm_sorted, b) > interp_log(peer, b)) {
                    if (std::isnan(*from)) *from = b;
                    *to = b;
                }
            }
        };
        above(dr_rms, &S.beats_from, &S.beats_to);
        above(mo_rms, &S.beats_mo_from, &S.beats_mo_to);
        // The bytes Draco needs for srmesh's best quality.
        for (size_t i = 1; i < dr_sorted.size(); ++i) {
            const double y0 = dr_sorted[i - 1].second, y1 = dr_sorted[i].second;
            if (std::isnan(S.draco_at_srm_best) && S.srm_best >= y0 && S.srm_best <= y1 && y1 > y0) {
                const double t = (S.srm_best - y0) / (y1 - y0);
                S.draco_at_srm_best = std::exp(std::log(dr_sorted[i - 1].first) * (1 - t) + std::log(dr_sorted[i].first) * t);
            }
        }
        if (std::isnan(S.draco_at_srm_best) && !dr_sorted.empty() && S.srm_best <= dr_sorted.front().second)
            S.draco_at_srm_best = dr_sorted.front().first;  // at most the 6-bit stream
        progress(name, "surface: Draco best %.1f dB at %zu B; srmesh best %.1f dB (Draco: %s B); srmesh above Draco from %s to %s B",
                 S.draco_best, S.draco_best_bytes, S.srm_best, num(S.draco_at_srm_best, 0).c_str(), num(S.beats_from, 0).c_str(),
                 num(S.beats_to, 0).c_str());
    }

    // ---- transmission: renders and image PSNR
    {
        Csv csv(dir + "/transmission.csv");
        csv.row("view,share_of_file,mode,chunk_bytes,total_bytes,image_psnr_db,object_pixels,vertex_psnr_db");
        const int px = opt.size ? opt.size : opt.quick ? 192 : 320;
        for (int vi = 0; vi < 2; ++vi) {
            const View &V = kViews[vi];
            srm::RenderOptions ro;
            ro.width = ro.height = px;
            srm::Camera cam;
            const srm_view base_view = make_view(V, SRM_MODE_VIEW_LIGHT);
            srm::camera_from_view(base_view, &cam, &ro);
            cam = srm::fit_camera(cam, {&full_mesh}, ro);
            const srm::Image full_img = srm::render(full_mesh, cam, ro);
            std::vector<srm::Image> cells;
            std::vector<std::string> captions;
            for (int bi = 0; bi < 3; ++bi) {
                const uint64_t budget = uint64_t(kTxShares[bi] * double(enc[0].info.file_size));
                for (int mode = 0; mode < 3; ++mode) {
                    Decoder d(enc[0].file, enc[0].info.levels);
                    const srm_view v = make_view(V, mode);
                    const uint64_t spent = d.spend(budget, &v);
                    const srm_mesh m = d.reconstruct();
                    const srm::Mesh mesh = to_mesh(m);
                    double se = 0;
                    for (size_t i = 0; i < full_mesh.positions.size(); ++i) {
                        const double dv = double(m.positions[i]) - full_mesh.positions[i];
                        se += dv * dv;
                    }
                    const double vdb = psnr(full_diag, std::sqrt(se / double(full_mesh.num_vertices())));
                    srm::Image img = srm::render(mesh, cam, ro);
                    const srm::ImageDifference diff = srm::compare_images(img, full_img);
                    S.image_psnr[vi][bi][mode] = diff.psnr;
                    csv.row("%s,%.2f,%s,%llu,%llu,%.3f,%zu,%.3f", V.name, kTxShares[bi], kModeNames[mode],
                            (unsigned long long)spent, (unsigned long long)(enc[0].info.head_size + spent), diff.psnr,
                            diff.pixels, vdb);
                    char cap[96];
                    std::snprintf(cap, sizeof cap, "%s, %.0f%%\n%.2f dB", kModeNames[mode], 100 * kTxShares[bi], diff.psnr);
                    cells.push_back(std::move(img));
                    captions.push_back(cap);
                }
                cells.push_back(full_img);
                captions.push_back(bi == 0 ? "full rate\n" + label_bytes(double(enc[0].info.file_size)) : "full rate\n");
            }
            srm::SheetOptions so;
            so.columns = 4;
            so.caption_scale = px >= 256 ? 2 : 1;
            srm::write_png(dir + "/transmission-" + V.name + ".png", grey_if_equal(srm::contact_sheet(cells, captions, so)));
            // The 20 % row alone, for a page.
            std::vector<srm::Image> row(cells.end() - 4, cells.end());
            std::vector<std::string> row_captions(captions.end() - 4, captions.end());
            row_captions.back() = "full rate\n" + label_bytes(double(enc[0].info.file_size));
            srm::write_png(dir + "/transmission-" + V.name + "-20.png",
                           grey_if_equal(srm::contact_sheet(row, row_captions, so)));
            progress(name, "transmission %s: view+light - view = %+.2f / %+.2f / %+.2f dB at 5 / 10 / 20 %%", V.name,
                     S.image_psnr[vi][0][2] - S.image_psnr[vi][0][1], S.image_psnr[vi][1][2] - S.image_psnr[vi][1][1],
                     S.image_psnr[vi][2][2] - S.image_psnr[vi][2][1]);
        }
        // Image PSNR against budget, per view and mode.
        std::vector<srm::Series> ss;
        for (int vi = 0; vi < 2; ++vi)
            for (int mode = 0; mode < 3; ++mode) {
                srm::Series s{std::string(kViews[vi].name) + ", " + kModeNames[mode], {}, {}};
                for (int bi = 0; bi < 3; ++bi) {
                    s.x.push_back(100 * kTxShares[bi]);
                    s.y.push_back(std::isinf(S.image_psnr[vi][bi][mode]) ? NAN : S.image_psnr[vi][bi][mode]);
                }
                ss.push_back(s);
            }
        srm::PlotOptions po;
        po.width = 640;
        po.height = 420;
        po.title = name + ": image PSNR over object pixels";
        po.x_label = "chunks, % of the file (after the head)";
        po.y_label = "image PSNR (dB)";
        srm::write_png(dir + "/transmission-psnr.png", srm::plot(ss, po));
    }
    S.seconds = now() - t_start;
    progress(name, "done in %.1f s", S.seconds);
    return S;
}

// ---- the run ------------------------------------------------------------------------

std::vector<std::string> list_meshes(const Options &opt) {
    std::vector<std::string> out;
    DIR *d = opendir(opt.meshes.c_str());
    if (!d) return out;
    while (dirent *e = readdir(d)) {
        const std::string n = e->d_name;
        bool ok = false;
        for (const char *x : {".obj", ".ply", ".off", ".glb", ".m"}) {
            const std::string ext = x;
            if (n.size() > ext.size() && n.compare(n.size() - ext.size(), std::string::npos, ext) == 0) ok = true;
        }
        // Same meshes as other files here: fandisk.m is fandisk.m.obj, and
        // Box_Draco.glb is Box.glb.
        if (!ok || n == "fandisk.m" || n == "Box_Draco.glb") continue;
        bool match = opt.filters.empty();
        for (const std::string &f : opt.filters)
            if (n.find(f) != std::string::npos) match = true;
        if (match) out.push_back(opt.meshes + "/" + n);
    }
    closedir(d);
    std::sort(out.begin(), out.end());
    return out;
}

void write_summary(const Options &opt, const std::vector<Summary> &all) {
    Csv csv(opt.out + "/summary.csv");
    std::string head =
        "mesh,faces,levels,file_bytes,head_bytes,fit_db,encode_s,gain_file_1bpv,gain_file_2bpv,gain_file_4bpv,"
        "gain_chunks_1bpv,gain_chunks_2bpv,gain_chunks_4bpv,model_err_eq6_scaled_db,model_err_eq6_unscaled_db,"
        "model_err_ref9_scaled_db,model_err_ref9_unscaled_db,draco_best_db,draco_best_bytes,srmesh_best_db,"
        "draco_bytes_at_srmesh_best,srmesh_reaches_draco_best_bytes,srmesh_above_draco_from_bytes,srmesh_above_draco_to_bytes,"
        "meshopt_best_db,srmesh_above_meshopt_from_bytes,srmesh_above_meshopt_to_bytes,vertices,index_bytes,layers,segments,"
        "prefix_gap_db,ranges_10,parts_10,ranges_30,parts_30,worst_margin_1_8bpv_db,worst_margin_at_bpv";
    for (double b : kBpv) head += ",srmesh_db_" + num(b, 2) + "bpv,peer_db_" + num(b, 2) + "bpv";
    for (int v = 0; v < 2; ++v)
        for (int b = 0; b < 3; ++b)
            for (int m = 0; m < 3; ++m)
                head += std::string(",image_db_") + kViews[v].name + "_" + std::to_string(int(100 * kTxShares[b])) + "_" +
                        (m == 2 ? "view_light" : kModeNames[m]);
    csv.row("%s,error", head.c_str());
    std::string md1 =
        "| mesh | faces | file B | head | scaling gain dB @ 1 / 2 / 4 bpv, file | chunks alone | model error dB, Eq. 6 / "
        "ref. [9] | Draco best dB (B) | srmesh best dB (Draco B) | srmesh above Draco, B | above meshopt chain, B |\n"
        "|---|---:|---:|---:|---|---|---|---|---|---|---|\n";
    std::string md3 =
        "| mesh | vertices | head B (bpv) | index B (% of file) | layers, segments | prefix below choice, dB | "
        "ranges + parts @ 10 / 30 % | srmesh - best peer, dB @ 0.25 / 0.5 / 1 / 2 / 4 / 8 / 16 bpv | least from 1 "
        "to 8 bpv, dB (at bpv) |\n"
        "|---|---:|---|---|---|---:|---|---|---|\n";
    std::string md4 =
        "| mesh | RMS surface PSNR dB @ 0.25 / 0.5 / 1 / 2 bpv: srmesh | Draco | meshopt chain | single meshopt LOD |\n"
        "|---|---|---|---|---|\n";
    std::string md2 =
        "| mesh | front 5 %: uniform / view / view+light dB | front 20 % | side 5 % | side 20 % | view+light - view, "
        "front / side @ 5 %, 20 % |\n|---|---|---|---|---|---|\n";
    for (const Summary &s : all) {
        std::string row = s.name + "," + std::to_string(s.faces) + "," + std::to_string(s.levels) + "," +
                          std::to_string(s.file_bytes) + "," + std::to_string(s.head_bytes);
        for (double v : {s.fit_psnr, s.encode_s, s.gain_total[0], s.gain_total[1], s.gain_total[2], s.gain_chunks[0],
                         s.gain_chunks[1], s.gain_chunks[2], s.model_err_eq6[0], s.model_err_eq6[1], s.model_err_ref9[0],
                         s.model_err_ref9[1], s.draco_best, double(s.draco_best_bytes), s.srm_best, s.draco_at_srm_best,
                         s.srm_match_bytes, s.beats_from, s.beats_to, s.meshopt_best, s.beats_mo_from, s.beats_mo_to})
            row += "," + num(v, std::abs(v) >= 1000 ? 0 : 2);
        for (double v : {double(s.vertices), double(s.index_bytes), double(s.layers), double(s.segments), s.prefix_gap,
                         double(s.ranges[0]), double(s.range_parts[0]), double(s.ranges[1]), double(s.range_parts[1]),
                         s.worst_margin, s.worst_at})
            row += "," + num(v, std::abs(v) >= 1000 ? 0 : 2);
        for (int k = 0; k < 7; ++k) row += "," + num(s.srm_at[k], 2) + "," + num(s.peer_at[k], 2);
        for (auto &v : s.image_psnr)
            for (auto &b : v)
                for (double x : b) row += "," + num(x, 2);
        csv.row("%s,\"%s\"", row.c_str(), s.error.c_str());
        if (!s.error.empty()) {
            md1 += "| " + s.name + " | error: " + s.error + " ||||||||||\n";
            continue;
        }
        auto h = [](double v) { return std::isnan(v) ? std::string("head") : num(v, 1); };
        const std::string beats = std::isnan(s.beats_from) ? "nowhere" : num(s.beats_from, 0) + " to " + num(s.beats_to, 0);
        const std::string beats_mo =
            std::isnan(s.beats_mo_from) ? "nowhere" : num(s.beats_mo_from, 0) + " to " + num(s.beats_mo_to, 0);
        char line[1024];
        std::snprintf(line, sizeof line, "| %s | %zu | %zu | %.0f %% | %s / %s / %s | %s / %s / %s | %s / %s | %.1f (%zu) | %.1f (%s) | %s | %s |\n",
                      s.name.c_str(), s.faces, s.file_bytes, 100.0 * double(s.head_bytes) / double(s.file_bytes),
                      h(s.gain_total[0]).c_str(), h(s.gain_total[1]).c_str(), h(s.gain_total[2]).c_str(),
                      h(s.gain_chunks[0]).c_str(), h(s.gain_chunks[1]).c_str(), h(s.gain_chunks[2]).c_str(),
                      num(s.model_err_eq6[0]).c_str(), num(s.model_err_ref9[0]).c_str(), s.draco_best, s.draco_best_bytes,
                      s.srm_best, num(s.draco_at_srm_best, 0).c_str(), beats.c_str(), beats_mo.c_str());
        md1 += line;
        {
            std::string m;
            for (int k = 0; k < 7; ++k) {
                char x[16];
                if (std::isnan(s.srm_at[k])) std::snprintf(x, sizeof x, "head");
                else if (std::isnan(s.peer_at[k])) std::snprintf(x, sizeof x, "no peer");
                else std::snprintf(x, sizeof x, "%+.1f", s.margin[k]);
                m += std::string(k ? " / " : "") + x;
            }
            const std::string worst = std::isnan(s.worst_margin)
                                          ? std::string("-")
                                          : (s.worst_margin >= 0 ? "+" : "") + num(s.worst_margin, 1) + " (" + num(s.worst_at, 2) + ")";
            std::snprintf(line, sizeof line, "| %s | %zu | %zu (%.2f) | %zu (%.1f %%) | %zu, %zu | %s | %zu + %zu / %zu + %zu | %s | %s |\n",
                          s.name.c_str(), s.vertices, s.head_bytes, 8.0 * double(s.head_bytes) / double(s.vertices),
                          s.index_bytes, 100.0 * double(s.index_bytes) / double(s.file_bytes), s.layers, s.segments,
                          num(s.prefix_gap, 2).c_str(), s.ranges[0], s.range_parts[0], s.ranges[1], s.range_parts[1],
                          m.c_str(), worst.c_str());
            md3 += line;
            auto four = [](const double *v) {
                std::string x;
                for (int k = 0; k < 4; ++k) x += std::string(k ? " / " : "") + (std::isnan(v[k]) ? "-" : num(v[k], 1));
                return x;
            };
            md4 += "| " + s.name + " | " + four(s.srm_at) + " | " + four(s.draco_at) + " | " + four(s.chain_at) + " | " +
                   four(s.lod_at) + " |\n";
        }
        auto t = [&](int v, int b) {
            return num(s.image_psnr[v][b][0], 1) + " / " + num(s.image_psnr[v][b][1], 1) + " / " + num(s.image_psnr[v][b][2], 1);
        };
        auto g = [&](int v, int b) {
            char x[16];
            std::snprintf(x, sizeof x, "%+.2f", s.image_psnr[v][b][2] - s.image_psnr[v][b][1]);
            return std::string(x);
        };
        md2 += "| " + s.name + " | " + t(0, 0) + " | " + t(0, 2) + " | " + t(1, 0) + " | " + t(1, 2) + " | " + g(0, 0) +
               " / " + g(1, 0) + ", " + g(0, 2) + " / " + g(1, 2) + " |\n";
    }
    const std::string md = md1 + "\n" + md3 + "\n" + md4 + "\n" + md2;
    std::FILE *f = std::fopen((opt.out + "/summary.md").c_str(), "w");
    if (f) {
        std::fputs(md.c_str(), f);
        std::fclose(f);
    }
    std::fputs(md.c_str(), stdout);
}

}  // namespace

int main(int argc, char **argv) {
    Options opt;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "eval: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--help" || a == "-h") {
            std::fputs(kHelp, stdout);
            return 0;
        } else if (a == "--meshes") opt.meshes = value();
        else if (a == "--out") opt.out = value();
        else if (a == "--mesh") opt.filters.push_back(value());
        else if (a == "--quick") opt.quick = true;
        else if (a == "--jobs") opt.jobs = std::max(1, std::atoi(value().c_str()));
        else if (a == "--layer-ratio") opt.layer_ratio = std::atof(value().c_str());
        else if (a == "--segment-trees") opt.segment_trees = std::atoi(value().c_str());
        else if (a == "--base-faces") opt.base_faces = std::atoi(value().c_str());
        else if (a == "--levels") opt.levels = std::atoi(value().c_str());
        else if (a == "--fit-target") opt.fit_target = std::atof(value().c_str());
        else if (a == "--grid-bits") opt.grid_bits = std::atoi(value().c_str());
        else if (a == "--base-bits") opt.base_bits = std::atoi(value().c_str());
        else if (a == "--reach") opt.reach = std::atoi(value().c_str());
        else if (a == "--creases") {
            opt.creases = value();
            if (opt.creases != "keep" && opt.creases != "ignore" && opt.creases != "best") {
                std::fprintf(stderr, "eval: --creases takes keep, ignore or best\n");
                return 2;
            }
        }
        else if (a == "--size") opt.size = std::min(2048, std::max(32, std::atoi(value().c_str())));
        else {
            std::fprintf(stderr, "eval: unknown option %s (see --help)\n", a.c_str());
            return 2;
        }
    }
    g_start = now();
    std::vector<std::string> files = list_meshes(opt);
    if (files.empty()) {
        std::fprintf(stderr, "eval: no meshes in %s%s\n", opt.meshes.c_str(), opt.filters.empty() ? "" : " match --mesh");
        return 1;
    }
    // Largest first, so that the jobs end together.
    std::vector<std::pair<size_t, std::string>> order;
    for (const std::string &f : files) {
        struct stat st;
        order.push_back({stat(f.c_str(), &st) == 0 ? size_t(st.st_size) : 0, f});
    }
    std::sort(order.rbegin(), order.rend());
    make_dir(opt.out);
    std::vector<Summary> results(order.size());
    std::vector<bool> skipped(order.size(), false);
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        for (size_t i; (i = next++) < order.size();) {
            const std::string &path = order[i].second;
            const std::string name = path.substr(path.find_last_of('/') + 1);
            try {
                if (opt.quick) {
                    const srm::Mesh m = srm::load_mesh(path);
                    if (m.num_faces() >= 25000) {
                        skipped[i] = true;
                        progress(name, "skipped (--quick)");
                        continue;
                    }
                }
                results[i] = evaluate(path, opt);
            } catch (const std::exception &e) {
                results[i].name = name;
                results[i].error = e.what();
                progress(name, "error: %s", e.what());
            }
        }
    };
    std::vector<std::thread> threads;
    for (int j = 0; j < opt.jobs; ++j) threads.emplace_back(worker);
    for (std::thread &t : threads) t.join();
    std::vector<Summary> kept;
    for (size_t i = 0; i < results.size(); ++i)
        if (!skipped[i]) kept.push_back(results[i]);
    std::sort(kept.begin(), kept.end(), [](const Summary &a, const Summary &b) { return a.faces > b.faces; });
    write_summary(opt, kept);
    std::fprintf(stderr, "eval: %zu meshes in %.1f s; written under %s/\n", kept.size(), now() - g_start, opt.out.c_str());
    return 0;
}
