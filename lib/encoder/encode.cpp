// encode.cpp - from an ordinary mesh to a container (spec/container.md).
//
// clean -> simplify to a base mesh -> code the base with libdraco and decode
// it with the C99 decoder -> level by level: predict each new vertex with the
// decoder's butterfly rule from the vertices a decoder will have, move it
// onto the input surface, quantize the difference (the wavelet) and rebuild
// the vertex exactly as a decoder will -> code every edge-based tree with
// SPIHT -> index with exact distortions -> write.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdarg>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

#include "codec_internal.hpp"
#include "geometry.hpp"
#include "geometry_triangle.hpp"
#include "parameterize.hpp"
#include "remesh.hpp"
#include "container_writer.hpp"
#include "parallel.hpp"
#include "rate_curve.hpp"

namespace srm {
namespace {

constexpr int32_t kPositionLimit = 1 << 29;  // as the decoder clamps

double seconds_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Lines of progress, each with the time since the encode began; `tag`
// goes before the text (which of two alternatives coded at once speaks).
// Lines from several threads go to the callback one at a time.
struct Progress {
    const EncodeOptions &o;
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    const char *tag = "";
    void say(const char *fmt, ...) const __attribute__((format(printf, 2, 3)));
};

void Progress::say(const char *fmt, ...) const {
    if (!o.progress) return;
    char line[512];
    const int n = std::snprintf(line, sizeof line, "[%7.2f s] %s", seconds_since(t0), tag);
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(line + n, sizeof line - size_t(n), fmt, ap);
    va_end(ap);
    static std::mutex one_at_a_time;
    std::lock_guard<std::mutex> lock(one_at_a_time);
    o.progress(o.progress_ctx, line);
}

// The time a stage has left at the rate it has gone so far: `done` of
// `total` units of its work since `start`; "" before there is a rate to
// go by (a second, and a hundredth of the work done) or at the end.
std::string time_left(std::chrono::steady_clock::time_point start, double done, double total) {
    const double s = seconds_since(start);
    if (!(done >= 0.01 * total) || !(done < total) || s < 1) return "";
    const double left = s * (total - done) / done;
    char text[64];
    if (left < 90)
        std::snprintf(text, sizeof text, ", about %.0f s left", std::max(1.0, left));
    else
        std::snprintf(text, sizeof text, ", about %.0f min left", left / 60);
    return text;
}

struct EdgeList {
    struct Item {
        srm_pt p, q;
        uint32_t vid;
    };
    std::vector<Item> items;
    static void add(void *ctx, const srm_pt *p, const srm_pt *q, uint32_t vid) {
        static_cast<EdgeList *>(ctx)->items.push_back({*p, *q, vid});
    }
};

// Base mesh in floats (positions and faces), as a decoder has it.
Mesh basef_of(const srm_grid &grid, const srm_draco_mesh &dm) {
    Mesh b;
    b.positions.resize(3 * size_t(dm.info.num_points));
    srm_grid_to_float(&grid, dm.positions, dm.info.num_points, b.positions.data());
    b.indices.assign(dm.indices, dm.indices + 3 * size_t(dm.info.num_faces));
    return b;
}

int auto_levels(size_t input_faces, size_t base_faces) {
    int l = 1;
    while (l < 6 && base_faces * (size_t(1) << (2 * l)) < input_faces) ++l;
    return l;
}

// Moves target (the fitted vertex) to the nearest point of the line
// through the prediction pred (grid units) along the frame's normal
// (axes[0..2]), if that point is within a fifth of the coarse edge
// st[0] -> st[1] of it and target is not on a face by a crease (crease:
// per input face), where sliding the sample along the surface would cut
// the crease's corner. The move is along the surface alone: the vertex
// keeps the height over it that the fit chose (reach.cpp moves the last
// levels off the surface, towards the input points their triangles pass
// by), which the point where that line meets the input would give up.
// Where the slide takes the vertex more than a fiftieth of the coarse
// edge further from the input than the fit put it (a thin part, a tight
// bend), it goes to where the line meets the input instead, if that is
// as near and off creases. pos: the coarse grid positions. Returns
// whether target moved.
bool snap_to_normal(const SurfaceIndex &surface, const std::vector<uint8_t> &crease, const srm_grid &grid,
                    double step, const int32_t *pos, const uint32_t st[4], const int32_t pred[3], const int32_t axes[9],
                    double target[3]) {
    if (axes[0] == 32768 && axes[4] == 32768) return false;  // no normal: the grid's axes
    const int32_t *a = &pos[3 * size_t(st[0])], *b = &pos[3 * size_t(st[1])];
    double origin[3], dir[3], edge2 = 0, t = 0;
    for (int c = 0; c < 3; ++c) {
        origin[c] = grid.origin[c] + pred[c] * step;
        dir[c] = axes[c] / 32768.0;
        edge2 += (double(b[c]) - a[c]) * (double(b[c]) - a[c]) * step * step;
        t += (target[c] - origin[c]) * dir[c];
    }
    double on[3], off2 = 0;
    for (int c = 0; c < 3; ++c) {
        on[c] = origin[c] + t * dir[c];
        off2 += (on[c] - target[c]) * (on[c] - target[c]);
    }
    if (!(edge2 > 0) || off2 > 0.04 * edge2) return false;
    const SurfaceIndex::Hit fitted = surface.closest(target);
    if (crease[fitted.face]) return false;
    const double edge = std::sqrt(edge2);
    if (std::sqrt(surface.closest(on).dist2) <= std::sqrt(fitted.dist2) + 0.02 * edge) {
        std::copy(on, on + 3, target);
        return true;
    }
    SurfaceIndex::Hit hit;
    if (!surface.intersect_line(origin, dir, edge, &hit)) return false;
    double d2 = 0;
    for (int c = 0; c < 3; ++c) d2 += (hit.point[c] - target[c]) * (hit.point[c] - target[c]);
    if (d2 > 0.04 * edge2 || crease[hit.face]) return false;
    std::copy(hit.point, hit.point + 3, target);
    return true;
}

// The items (index into item_of's values) whose vertex slid (slid[item])
// and is a corner of a lattice face (tris: 3 per face) that faces against
// the surface it stands for (surface_normal: 3 per face, zero where none)
// at the grid positions pos, each once, in face order.
std::vector<size_t> slid_on_turned(const std::vector<uint32_t> &tris, const std::vector<double> &surface_normal,
                                   const std::vector<int32_t> &pos, const std::vector<int32_t> &item_of,
                                   const std::vector<uint8_t> &slid) {
    using geom::Vec;
    auto at = [&](uint32_t v) { return Vec{double(pos[3 * size_t(v)]), double(pos[3 * size_t(v) + 1]), double(pos[3 * size_t(v) + 2])}; };
    std::vector<size_t> out;
    std::vector<uint8_t> taken(slid.size(), 0);
    for (size_t f = 0; 3 * f + 2 < surface_normal.size(); ++f) {
        const uint32_t *t = &tris[3 * f];
        const Vec sn = geom::load(&surface_normal[3 * f]);
        if (sn.x == 0 && sn.y == 0 && sn.z == 0) continue;  // no surface to face
        if (geom::dot(geom::cross(at(t[1]) - at(t[0]), at(t[2]) - at(t[0])), sn) > 0) continue;
        for (int k = 0; k < 3; ++k) {
            const int32_t j = item_of[t[k]];
            if (j >= 0 && slid[size_t(j)] && !taken[size_t(j)]) {
                taken[size_t(j)] = 1;
                out.push_back(size_t(j));
            }
        }
    }
    return out;
}

// The samples a side, and the seed, of every prefix and single-rate file
// measured against the input: measured alike, their PSNRs compare (and a
// prefix measured once, for one choice, serves the next). By area alone
// (Sampling::area), the measure is an unbiased estimate of the RMS over
// both surfaces whatever the meshes' vertex counts, and 20,000 points a
// side put its standard deviation over seeds at 0.04 to 0.09 dB (horse,
// rocker-arm, fandisk and Duck, prefixes at 0.5 to 8 bits per input
// vertex) and 0.13 to 0.18 dB on whole files (rocker-arm, fandisk,
// camelhead: there the error is in fewer, larger places); two files'
// prefixes share the input's points, so their difference varies less.
// 50,000 points took a sixth to a third more of the encode, for the same
// files on those three. With every vertex as well, the rebuilt mesh's
// vertices (four times as many a level) were most of the work, and the
// weight of the input's own grew as the points were made fewer.
constexpr size_t kPrefixSamples = 20000;
constexpr uint32_t kPrefixSeed = 1;
constexpr Sampling kPrefixSampling = Sampling::area;
// The fit's measure, which weighs each fit against the target and the
// fit of a level fewer (by 1.5 dB): its RMS by area too, where 50,000
// points a side put the standard deviation over seeds at 0.01 to 0.07 dB
// on the prefixes above and 0.06 to 0.12 on whole files; its Hausdorff
// distance over those and every vertex (the fitted mesh's, queried
// against the input's small index, are the cheap ones). About half the
// time the report's measure takes.
constexpr size_t kFitSamples = 50000;
constexpr uint32_t kFitSeed = 1;
constexpr Sampling kFitSampling = Sampling::area_with_vertex_max;
// The report's measure of the file kept, once: every vertex of both meshes
// (where far points often are) and 200,000 points a side, as
// compare_surfaces and `make eval` measure.
constexpr size_t kReportSamples = 200000;
constexpr uint32_t kReportSeed = 1;

// RMS surface PSNR against the input (`from`: DistanceFrom(input,
// kPrefixSamples, kPrefixSeed, index, kPrefixSampling)) of what the first
// `bytes` of a container rebuild at level L, read front to back. The
// rebuilt mesh's index is *own refitted in place if that holds one (an
// index of another prefix of the file at L: the same faces), else a copy
// of `like` refitted if that is given, else built, and then kept in *own
// if that is given.
double prefix_psnr(const std::vector<uint8_t> &file, size_t bytes, uint32_t L, const DistanceFrom &from,
                   int threads, const SurfaceIndex *like, std::unique_ptr<SurfaceIndex> *own) {
    srm_info info;
    if (srm_read_header(file.data(), file.size(), &info) != SRM_OK) throw Error("internal: bad header written");
    bytes = std::min(bytes, file.size());
    std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, L));
    srm_decoder *dec = nullptr;
    srm_mesh out;
    uint64_t taken = 0;
    srm_error e = srm_decoder_init(&dec, ws.data(), ws.size(), file.data(), bytes, L);
    if (e == SRM_OK && bytes > info.head_size)
        e = srm_decoder_feed_stream(dec, info.head_size, file.data() + info.head_size, bytes - size_t(info.head_size),
                                    &taken);
    if (e == SRM_OK) e = srm_decoder_reconstruct(dec, &out);
    if (e != SRM_OK) throw Error(std::string("internal: a prefix does not decode: ") + srm_error_string(e));
    Mesh m;
    m.positions.assign(out.positions, out.positions + 3 * size_t(out.num_vertices));
    m.indices.assign(out.indices, out.indices + 3 * size_t(out.num_faces));
    if (own && *own) {
        (*own)->refit(m);
        return from.to(m, **own, threads).psnr_rms;
    }
    std::unique_ptr<SurfaceIndex> index = like ? std::make_unique<SurfaceIndex>(m, *like) : std::make_unique<SurfaceIndex>(m);
    const double psnr = from.to(m, *index, threads).psnr_rms;
    if (own) *own = std::move(index);
    return psnr;
}

// One prefix to measure: the first `bytes` of `file`, at level L.
struct PrefixJob {
    const std::vector<uint8_t> *file;
    size_t bytes;
    uint32_t L;
};

// Above this many faces at the finest level, alternatives are not held
// in memory at once (a decoded prefix with its surface index and samples
// takes over 100 bytes a face): their inner work takes the threads instead.
constexpr size_t kLargeFaces = size_t(1) << 19;

// prefix_psnr of every job against `from` (the input's, DistanceFrom(input,
// kPrefixSamples, kPrefixSeed, index, kPrefixSampling)), in job order. The
// jobs run at once on up to `threads` threads (each its own decoder and
// measurement) or, for meshes of more than kLargeFaces faces (`large`),
// one after the other, each measuring on all of them. The prefixes of one file at one level share
// their faces: the first one's surface index is built, and the others'
// refitted from it (bunny's 397,312 faces: about 40 ms against 290 for a
// build); for a large mesh, one file's jobs after the other's, refitting
// one index in place, so that no two are held at once.
std::vector<double> prefix_psnrs(const std::vector<PrefixJob> &jobs, const DistanceFrom &from, int threads, bool large,
                                 const Progress &progress) {
    std::vector<double> psnr(jobs.size());
    if (jobs.empty()) return psnr;
    // The first job of each file and level, and each job's group.
    std::vector<size_t> first, group(jobs.size());
    for (size_t i = 0; i < jobs.size(); ++i) {
        size_t g = 0;
        while (g < first.size() && !(jobs[first[g]].file == jobs[i].file && jobs[first[g]].L == jobs[i].L)) ++g;
        if (g == first.size()) first.push_back(i);
        group[i] = g;
    }
    std::mutex m;
    size_t done = 0;
    const auto start = std::chrono::steady_clock::now();
    auto finished = [&] {
        std::lock_guard<std::mutex> lock(m);
        ++done;
        if (done < jobs.size())
            progress.say("measured %zu of %zu prefixes%s", done, jobs.size(),
                         time_left(start, double(done), double(jobs.size())).c_str());
    };
    if (large) {
        for (size_t g = 0; g < first.size(); ++g) {
            std::unique_ptr<SurfaceIndex> own;
            for (size_t i = 0; i < jobs.size(); ++i)
                if (group[i] == g) {
                    psnr[i] = prefix_psnr(*jobs[i].file, jobs[i].bytes, jobs[i].L, from, threads, nullptr, &own);
                    finished();
                }
        }
        return psnr;
    }
    std::vector<size_t> rest;
    for (size_t i = 0; i < jobs.size(); ++i)
        if (first[group[i]] != i) rest.push_back(i);
    std::vector<std::unique_ptr<SurfaceIndex>> shape(first.size());
    auto each = [&](size_t n) { return std::max<int>(1, threads / int(std::max<size_t>(1, n))); };
    parallel_for(threads, first.size(), [&](size_t g) {
        const PrefixJob &j = jobs[first[g]];
        psnr[first[g]] = prefix_psnr(*j.file, j.bytes, j.L, from, each(first.size()), nullptr, &shape[g]);
        finished();
    });
    parallel_for(threads, rest.size(), [&](size_t r) {
        const PrefixJob &j = jobs[rest[r]];
        psnr[rest[r]] = prefix_psnr(*j.file, j.bytes, j.L, from, each(rest.size()), shape[group[rest[r]]].get(), nullptr);
        finished();
    });
    return psnr;
}

// What encode_once works out for one input and one set of options, the
// levels and the base's faces aside, and another encode_once with the same
// finds the same: encode_levels codes a level fewer over the base of its
// first file, and encode() a level more, which would simplify the input
// (4.4 of bunny's 33 s on one core) and fit those levels again.
struct FitMemo {
    uint32_t L;
    FitResult fit;
    FaceChecks fid;
    SurfaceDistance d;
};
struct BaseMemo {
    size_t target;  // MapOptions::target_faces
    SurfaceMap map;
    std::vector<FitMemo> fits;  // levels fitted on the way to more
    Placement placed;           // the normal placement of the most levels fitted (fit_semiregular)
    // Whether a simplification to `faces` gives this map. The collapses come
    // in an order the target has no part in; it only stops them at the
    // first count at or below it. So a run that stopped there, at F faces,
    // is also the run for any target from F up to its own, and one that ran
    // out of collapses above its target, the run for any target up to F: a
    // run to F stops where this one reached F, and this one only tried the
    // looser stages after that in vain (the map is the same; the stage it
    // ended in and its count of refused folds, which say how the run went,
    // are not).
    bool serves(size_t faces) const {
        const size_t F = map.base.num_faces();
        return F <= target ? F <= faces && faces <= target : faces <= F;
    }
    const FitMemo *fit_at(uint32_t L) const {
        for (const FitMemo &f : fits)
            if (f.L == L) return &f;
        return nullptr;
    }
};
struct EncodeMemos;
struct EncodeMemo {
    std::vector<BaseMemo> bases;
    // The collapses of the last simplification run (have_log): a base it
    // passed without keeping its map is had again from them.
    SimplifyLog log;
    bool have_log = false;
    EncodeMemos *owner = nullptr;  // which holds the input's context
};

// Whether the cleaned input has crease lines (false where cleaning fails:
// the encode itself then says why).
bool has_creases(const Mesh &input) {
    try {
        for (const auto &l : crease_graph(clean(input, nullptr)))
            if (!l.empty()) return true;
    } catch (const Error &) {
    }
    return false;
}

// What every measure against the input shares in one encode: the cleaned
// input, its surface index, and the samples each kind of measure draws
// from it (the same count and seed every time, so the same points): made
// once rather than for each alternative coded and each comparison.
struct InputContext {
    Mesh mesh;
    std::unique_ptr<SurfaceIndex> index;
    // The fit's measure, surface_distance(mesh, b, kFitSamples, kFitSeed,
    // threads, index, kFitSampling), and prefix_psnr's, DistanceFrom(mesh,
    // kPrefixSamples, kPrefixSeed, index, kPrefixSampling).
    std::unique_ptr<DistanceFrom> fit_from, prefix_from;
    explicit InputContext(const Mesh &input) : mesh(clean(input, nullptr)) {
        index = std::make_unique<SurfaceIndex>(mesh);
        fit_from = std::make_unique<DistanceFrom>(mesh, kFitSamples, kFitSeed, index.get(), kFitSampling);
        prefix_from = std::make_unique<DistanceFrom>(mesh, kPrefixSamples, kPrefixSeed, index.get(), kPrefixSampling);
    }
    InputContext(const InputContext &) = delete;  // the measures hold references to mesh and index
    InputContext &operator=(const InputContext &) = delete;
};

// What encode() works out once for all its alternatives: the maps and fits
// of each crease choice (with the input's crease lines kept as base edges,
// or not), which the larger bases and the level more reuse as
// encode_levels does. Each choice has its own, so that encode_creases may
// code both at once; an input without creases has one, both choices being
// the same. And the input's context, which they all measure against.
struct EncodeMemos {
    bool input_has_creases = false;
    EncodeMemo keep, ignore;
    EncodeMemo *of(const EncodeOptions &o) {
        return o.creases == EncodeOptions::Creases::ignore || !input_has_creases ? &ignore : &keep;
    }
    // The context of `input`, made by the first caller (once its own
    // cleaning has said whatever is wrong with the input); the threads
    // that code two crease choices at once share it.
    const InputContext &input(const Mesh &raw) {
        std::call_once(made_, [&] { context_ = std::make_unique<InputContext>(raw); });
        return *context_;
    }
    EncodeMemos() { keep.owner = ignore.owner = this; }
    EncodeMemos(const EncodeMemos &) = delete;
    EncodeMemos &operator=(const EncodeMemos &) = delete;

private:
    std::once_flag made_;
    std::unique_ptr<InputContext> context_;
};

}  // namespace

static std::vector<uint8_t> encode_once(const Mesh &input, const EncodeOptions &o, EncodeReport *report,
                                        EncodeMemo *memo = nullptr, bool within_4x = false) {
    const auto t0 = std::chrono::steady_clock::now();
    Progress progress{o};
    EncodeReport rep;
    check_options(o);
    const int threads = resolve_threads(o.threads);

    // 1. Clean.
    CleanReport cr;
    const Mesh mesh = clean(input, &cr);
    rep.input_vertices = mesh.num_vertices();
    rep.input_faces = mesh.num_faces();
    {
        char line[256];
        std::snprintf(line, sizeof line,
                      "welded %zu vertices; removed %zu degenerate and %zu duplicate faces, %zu unused vertices; "
                      "flipped %zu faces; split %zu non-manifold vertices",
                      cr.welded_vertices, cr.degenerate_faces, cr.duplicate_faces, cr.unused_vertices,
                      cr.flipped_faces, cr.split_vertices);
        rep.cleaning = line;
    }
    if (mesh.num_faces() < 4) throw Error("the mesh has fewer than 4 triangles after cleaning");
    progress.say("input: %zu vertices, %zu faces (%s)", rep.input_vertices, rep.input_faces, rep.cleaning.c_str());

    // 2.-4. Base mesh, its coding and the fitted semi-regular mesh over it.
    // Default base: from the head's budget (below). When the fit then
    // misses the fidelity target at every level the rules allow (a small
    // or faceted input whose creases a coarse lattice cannot follow), the
    // base grows fourfold, up to the input's own faces, twice at most,
    // while the head stays within its budget, and the best fit is kept.
    const Topology tin = topology(mesh);
    // The input's index and measures: the encode's, shared by all its
    // alternatives (the same mesh, cleaned the same way), else its own.
    std::unique_ptr<InputContext> own_input;
    if (!memo || !memo->owner) own_input = std::make_unique<InputContext>(input);
    const InputContext &in = own_input ? *own_input : memo->owner->input(input);
    const SurfaceIndex &surface = *in.index;
    // Crease lines the base keeps as edges (creases.cpp), if the mesh has any.
    const std::vector<std::vector<uint32_t>> creases =
        o.creases == EncodeOptions::Creases::ignore ? std::vector<std::vector<uint32_t>>() : crease_graph(mesh);
    {
        size_t ends = 0, edges = 0;
        for (const auto &l : creases) {
            edges += l.size();
            ends += !l.empty() && l.size() != 2;
        }
        if (edges) progress.say("creases: %zu edges, %zu corners, kept in the base", edges / 2, ends);
    }
    // The base mesh is coded on a grid of two bits fewer (at least 8),
    // which the container's grid refines (srm_grid's shift): the head
    // carries six fewer bits a base vertex (horse's base 14 % fewer bytes),
    // whose error, about a step and a half of the grid, reaches only the
    // wavelets next to the base's vertices, at their low bit planes. Against
    // a base on the grid itself, on the shared meshes, that moves the
    // margin over the peers by -0.1 to +1.9 dB at 0.25 to 1 bit per input
    // vertex and -0.4 to +5.3 above (the head's savings also change the
    // bases chosen); one bit fewer gained about half as much on fandisk
    // and horse, four fewer lost 0.9 and 1.3 dB on fandisk at 4 and 8.
    const int base_bits = o.base_bits > 0 ? o.base_bits : std::max(8, o.grid_bits - 2);
    // The largest base the encoder chooses itself (encode() too).
    const size_t base_cap = std::max<size_t>(64, std::min<size_t>(512, mesh.num_faces() / 32));
    struct Attempt {
        SurfaceMap map;
        std::vector<uint8_t> draco, dws;
        std::vector<int32_t> base_grid;  // the base's positions on the container's grid
        srm_draco_mesh dm{};
        BaseTopology bt;
        FitResult fit;
        uint32_t L = 0;
        double psnr = -1e300, psnr_hausdorff = 0;
        size_t flipped = 0, degenerate = 0;
    };
    auto attempt = [&](size_t want_base) {
        std::unique_ptr<Attempt> A(new Attempt);
        // The simplification keeps the topology by construction (link
        // condition) and maps the input onto the base (parameterize.hpp).
        MapOptions mo;
        mo.target_faces = want_base;
        mo.creases = creases;
        mo.threads = threads;
        // The time left counts each collapse from N faces down to f as
        // 1 + 0.15 N / f units: a collapse carries the input vertices
        // mapped into its star, about N / f of them, and the shared meshes
        // and the torus of a million faces take about that long. The rate
        // is taken from the first line on (the collapses' start).
        struct MapProgress {
            const Progress *p;
            double input_faces;
            std::chrono::steady_clock::time_point start{};
            double work0 = -1;
            double work(double faces) const {
                return input_faces - faces + 0.15 * input_faces * std::log(input_faces / std::max(1.0, faces));
            }
            static void say(void *ctx, size_t faces, size_t target) {
                MapProgress &m = *static_cast<MapProgress *>(ctx);
                if (m.work0 < 0) {
                    m.start = std::chrono::steady_clock::now();
                    m.work0 = m.work(double(faces));
                }
                m.p->say("simplifying: %zu faces, target %zu%s", faces, target,
                         time_left(m.start, m.work(double(faces)) - m.work0, m.work(double(target)) - m.work0).c_str());
            }
        } mp{&progress, double(mesh.num_faces())};
        mo.progress = MapProgress::say;
        mo.progress_ctx = &mp;
        size_t memo_base = memo ? memo->bases.size() : 0;
        for (size_t i = 0; memo && i < memo->bases.size(); ++i)
            if (memo->bases[i].serves(want_base)) {
                memo_base = i;
                break;
            }
        if (memo && memo_base < memo->bases.size()) {
            A->map = memo->bases[memo_base].map;
            progress.say("simplifying: as a run before did on its way (%zu faces)",
                         memo->bases[memo_base].map.base.num_faces());
        } else if (!memo) {
            A->map = simplify_with_map(mesh, mo);
        } else {
            // The run passes the larger bases encode() may ask for next, at
            // twice this one's faces (and so on up to the cap): their maps
            // are taken on the way (bunny: 4.4 s a simplification on one
            // core). Twice this target, or twice one less, where the run
            // stops a face below it.
            std::vector<size_t> targets{want_base};
            for (size_t k = 2; want_base > 1 && k * (want_base - 1) <= std::min(base_cap, mesh.num_faces()); k *= 2)
                for (size_t t : {k * want_base, k * (want_base - 1)})
                    if (t <= std::min(base_cap, mesh.num_faces())) targets.push_back(t);
            // A base the last run passed (one that stopped short, its
            // collapses run out, asked for a base of twice its faces:
            // fandisk's 124 after 62) comes from its collapses made again
            // without the search for them, the same map (0.03 of fandisk's
            // 0.4 s a run).
            std::vector<SurfaceMap> maps;
            if (memo->have_log && (memo->log.ran_out || want_base >= memo->log.end_faces)) {
                progress.say("simplifying: the collapses of the run before, made again (to %zu faces)", want_base);
                maps = replay_with_maps(mesh, mo, memo->log, targets);
            } else {
                maps = simplify_with_maps(mesh, mo, targets, &memo->log);
                memo->have_log = true;
            }
            A->map = maps[0];
            for (size_t i = 0; i < maps.size(); ++i) memo->bases.push_back({targets[i], std::move(maps[i]), {}, {}});
        }
        const SurfaceMap &map = A->map;
        const Mesh &base = map.base;
        const Topology tbase = topology(base);
        if (tbase.genus != tin.genus || tbase.boundary_loops != tin.boundary_loops || tbase.components != tin.components)
            throw Error("internal: simplification changed the topology");
        if (base.num_faces() > want_base + want_base / 2)
            progress.say("note: the topology and shape limits stop simplification at %zu faces (target %zu)",
                         base.num_faces(), want_base);
        uint32_t L = uint32_t(o.levels > 0 ? o.levels : auto_levels(mesh.num_faces(), base.num_faces()));
        progress.say("base mesh: %zu vertices, %zu faces; %u levels%s", base.num_vertices(), base.num_faces(), L,
                     o.levels > 0 ? "" : " to start with");

        // 3. Base through libdraco and back through the C99 decoder: everything
        // below builds on what a decoder will have.
        const int base_shift = o.grid_bits - base_bits;
        DracoOptions dopt;
        dopt.quantization_bits = base_bits;
        A->draco = encode_draco(base, dopt);
        const std::vector<uint8_t> &draco = A->draco;
        srm_draco_info dinfo;
        srm_error e = srm_draco_probe(draco.data(), draco.size(), &dinfo);
        A->dws.assign(e == SRM_OK ? srm_draco_workspace_size(&dinfo) : 0, 0);
        std::vector<uint8_t> &dws = A->dws;
        srm_draco_mesh &dm = A->dm;
        if (e == SRM_OK) e = srm_draco_decode(draco.data(), draco.size(), dws.data(), dws.size(), &dm);
        if (e != SRM_OK) throw Error(std::string("internal: the base mesh does not decode: ") + srm_error_string(e));
        const uint32_t V0 = dm.info.num_points;
        // On the container's grid, which has base_shift more bits (srm_grid).
        A->base_grid.resize(3 * size_t(V0));
        for (size_t i = 0; i < A->base_grid.size(); ++i)
            A->base_grid[i] = int32_t(uint32_t(dm.positions[i]) << base_shift);
        dm.positions = A->base_grid.data();
        dm.grid.bits += uint32_t(base_shift);
        dm.grid.shift = uint32_t(base_shift);
        BaseTopology &bt = A->bt;
        bt.build(std::vector<uint32_t>(dm.indices, dm.indices + 3 * size_t(dm.info.num_faces)), V0);
        const srm_grid grid = dm.grid;
        if (!map.crease_edges.empty()) {
            std::vector<double> xyz(3 * size_t(V0));
            const double step = grid_step(grid);
            for (size_t i = 0; i < xyz.size(); ++i) xyz[i] = grid.origin[i % 3] + double(dm.positions[i]) * step;
            bt.set_creases(crease_edges_of(bt.topo, match_base_vertices(xyz.data(), V0, map), map));
        }
        const srm_topo &topo = bt.topo;

        // 4. Fit the semi-regular mesh (remesh.cpp), then code it level by level
        // in closed loop: each wavelet is the fitted position minus the
        // prediction from the positions a decoder will have rebuilt.
        // With levels left to the encoder, add levels while the fitted mesh is
        // below the fidelity target and a level still buys at least 1.5 dB, up
        // to 6 levels, 2^21 faces and 16 times the input's faces.
        FitOptions fo;
        fo.repair_passes = o.repair_passes;
        fo.relax_passes = o.relax_passes;
        fo.normal_placement = o.normal_placement;
        fo.reach_passes = o.reach_passes;
        // The input's far points (reach_tips): farther than ten times the
        // RMS distance of the ceiling, 20 dB below it over the diagonal
        // (65 dB at the default 85).
        const double diag = bbox_diagonal(mesh);
        fo.tip_tolerance = diag * std::pow(10.0, -(o.ceiling_db - 20.0) / 20.0);
        fo.threads = threads;
        // Half the RMS distance of the fidelity target.
        fo.relax_tolerance = diag * std::pow(10.0, -(o.fit_target_db + 6.0) / 20.0);
        // The placement's time left counts its vertices: level l has a
        // quarter of the vertices of level l + 1, and takes about that share.
        struct LevelProgress {
            const Progress *p;
            std::chrono::steady_clock::time_point start;
            static void say(void *ctx, const char *stage, uint32_t done, uint32_t total) {
                LevelProgress &lp = *static_cast<LevelProgress *>(ctx);
                if (std::strcmp(stage, "placing") != 0) {
                    lp.p->say("fitting: %s %u (at most %u)", stage, done, total);
                    return;
                }
                if (done == 0) {
                    lp.start = std::chrono::steady_clock::now();
                    return;
                }
                const double all = std::ldexp(1.0, int(2 * total)) - 1, so_far = std::ldexp(1.0, int(2 * done)) - 1;
                lp.p->say("fitting %u levels: level %u placed%s", total, done,
                          time_left(lp.start, so_far, all).c_str());
            }
        } lp{&progress, std::chrono::steady_clock::now()};
        fo.progress = LevelProgress::say;
        fo.progress_ctx = &lp;
        FitResult &fit = A->fit;
        double &fit_psnr = A->psnr;
        Placement last;  // of the levels fitted before, without a memo
        for (uint32_t tryL = L;; ++tryL) {
            const uint32_t tn = 1u << tryL;
            if (srm_lattice_vertex_count(&topo, tn) == 0)
                throw Error("the semi-regular mesh would have more than 2^31 vertices; use fewer levels");
            const FitMemo *known = memo ? memo->bases[memo_base].fit_at(tryL) : nullptr;
            FitResult f;
            FaceChecks fid;
            SurfaceDistance d;
            if (known) {
                f = known->fit;
                fid = known->fid;
                d = known->d;
            } else {
                // A fit of fewer levels over this base gives its placement
                // (bunny's level more: levels 1 to 4 took 1.4 of its fit's
                // 6.3 s on one core), and this one is kept while a level
                // more may follow.
                Placement &before = memo ? memo->bases[memo_base].placed : last;
                const bool more = size_t(topo.num_faces) * tn * tn * 4 <= (size_t(1) << 21);
                Placement now;
                f = fit_semiregular(topo, tryL, dm.positions, grid, mesh, surface, map, fo,
                                    before.levels > 0 && before.levels < tryL ? &before : nullptr, more ? &now : nullptr);
                if (more && now.levels > before.levels) before = std::move(now);
                Mesh fm;
                fm.indices.resize(3 * size_t(topo.num_faces) * tn * tn);
                srm_lattice_triangles(&topo, tn, fm.indices.data());
                fm.positions.assign(f.targets.begin(), f.targets.end());
                const Mesh basef = basef_of(grid, dm);
                fid = check_faces(fm, f.surface_normal, surface, mesh, size_t(tn) * tn, &basef);
                d = in.fit_from->to(fm, threads);
            }
            progress.say("fitted %u levels: %.1f dB RMS, %.1f dB Hausdorff, %zu faces flipped, %zu degenerate; "
                         "%zu vertices through the map, %zu outside it, %zu relaxation moves, %zu repair moves "
                         "(%zu then back towards the surface), %zu moved off the surface, %zu normal moves, %zu base faces "
                         "at midpoints, %zu moves across towards the input, %zu onto its far points",
                         tryL, d.psnr_rms, d.psnr_hausdorff, fid.flipped, fid.degenerate, f.stats.mapped,
                         f.stats.unmapped, f.stats.relaxed, f.stats.moved, f.stats.returned, f.stats.untangled,
                         f.stats.normal_moves, f.stats.plain_faces, f.stats.reached, f.stats.tips);
            if (tryL > L && d.psnr_rms < fit_psnr + 1.5) {
                progress.say("keeping %u levels: one more buys too little", L);
                break;
            }
            L = tryL;
            fit = std::move(f);
            fit_psnr = d.psnr_rms;
            A->flipped = fid.flipped;
            A->degenerate = fid.degenerate;
            A->psnr_hausdorff = d.psnr_hausdorff;
            const size_t next_faces = size_t(topo.num_faces) * tn * tn * 4;
            if (o.levels > 0 || d.psnr_rms >= o.fit_target_db || tryL >= 6 || next_faces > (size_t(1) << 21) ||
                next_faces > 16 * mesh.num_faces() || (within_4x && next_faces >= 4 * mesh.num_faces()))
                break;
            // A level more is fitted; a file with this many levels over the
            // same base (encode_levels) starts from here. The last fit is
            // not kept: it is the largest, and no file asks for it again.
            if (memo && !known) memo->bases[memo_base].fits.push_back({tryL, fit, fid, d});
        }
        A->L = L;
        return A;
    };
    // The base mesh from the head's budget: what a client needs before its
    // first picture (header, base mesh, index part 0) is to cost at most a
    // quarter bit per input vertex. A base of F faces costs about 95 + 2.8 F
    // bytes at 14 bits (edgebreaker, 2.4 to 2.8 a face on the shared meshes),
    // most of it positions, so 2.8 F b / 14 at b bits; the header about 30
    // and part 0 about 30. The base is the
    // largest that fits, within the old bounds (input faces / 32 within
    // 64..512) and at least 16 faces: small inputs get a coarse base with
    // more levels above it.
    const double head_budget = double(mesh.num_vertices()) / 32.0;
    auto head_estimate = [&](double faces) { return 30 + 30 + 95 + 2.8 * faces * base_bits / 14.0; };
    size_t want_base = o.base_faces > 0 ? size_t(o.base_faces) : base_cap;
    if (o.base_faces == 0) {
        const double fit = (head_budget - head_estimate(0)) / (head_estimate(1) - head_estimate(0));
        want_base = size_t(std::max(16.0, std::min(double(base_cap), std::floor(fit))));
        want_base = std::min(want_base, mesh.num_faces());
    }
    progress.say("head budget %.0f bytes (0.25 bits per input vertex): a base of %zu faces", head_budget, want_base);
    std::unique_ptr<Attempt> best = attempt(want_base);
    for (int grow = 0; grow < 2 && o.base_faces == 0 && o.levels == 0 && best->psnr < o.fit_target_db &&
                       want_base < mesh.num_faces() &&
                       head_estimate(double(std::min(mesh.num_faces(), 4 * want_base))) <= head_budget;
         ++grow) {
        want_base = std::min(mesh.num_faces(), 4 * want_base);
        progress.say("the fit misses %.1f dB at %.1f dB: again with a base of %zu faces", o.fit_target_db, best->psnr,
                     want_base);
        std::unique_ptr<Attempt> next;
        try {
            next = attempt(want_base);
        } catch (const Error &err) {  // the fit already made stands
            progress.say("note: a base of %zu faces fails (%s); keeping the fit made", want_base, err.what());
            break;
        }
        if (next->psnr > best->psnr) best = std::move(next);
    }
    // Which faces the fit turns over depends on where the simplifier
    // stops, and erratically so on coarse bases (camelhead: 1 face at 39
    // and 49 base faces, 54 at 45): where more than one fitted face in
    // 10,000 is turned, a base a sixth smaller, once, and the better kept
    // (fewer turned faces, then the better fit).
    if (o.base_faces == 0 && best->flipped * 10000 > size_t(best->bt.topo.num_faces) << (2 * best->L) &&
        want_base * 5 / 6 >= 16) {
        const size_t fewer = want_base * 5 / 6;
        progress.say("%zu fitted faces turned over: again with a base of %zu faces", best->flipped, fewer);
        try {
            std::unique_ptr<Attempt> next = attempt(fewer);
            if (next->flipped < best->flipped || (next->flipped == best->flipped && next->psnr > best->psnr))
                best = std::move(next);
        } catch (const Error &err) {
            progress.say("note: a base of %zu faces fails (%s); keeping the fit made", fewer, err.what());
        }
    }
    const SurfaceMap &map = best->map;
    const std::vector<uint8_t> &draco = best->draco;
    const srm_draco_mesh &dm = best->dm;
    const srm_topo &topo = best->bt.topo;
    const srm_grid grid = dm.grid;
    const double step = grid_step(grid);
    const FitResult &fit = best->fit;
    const uint32_t L = best->L;
    const uint32_t V0 = dm.info.num_points;
    rep.map_clamped = map.clamped;
    rep.remesh_flipped = best->flipped;
    rep.remesh_degenerate = best->degenerate;
    rep.remesh_psnr = best->psnr;
    rep.remesh_psnr_hausdorff = best->psnr_hausdorff;
    rep.fit_mapped = fit.stats.mapped;
    rep.fit_unmapped = fit.stats.unmapped;
    const uint32_t n = 1u << L;
    const uint32_t V = srm_lattice_vertex_count(&topo, n);
    const std::vector<uint8_t> crease = faces_near_creases(mesh, face_unit_normals(mesh), true);
    const uint32_t T = topo.num_edges;
    const bool large = size_t(topo.num_faces) * n * n > kLargeFaces;
    // 4 to 7, for one form of the wavelets: local frames or vectors.
    // The streams cut into segments of G trees, and the container they make.
    struct Segmented {
        uint32_t G = 0, S = 0;
        size_t stream_bytes = 0;
        ContainerLayout layout;
        std::vector<uint8_t> file;
    };
    struct Coded : Segmented {
        std::vector<int32_t> pos;  // the full-rate grid positions
        std::vector<double> energy, tangential;
        std::vector<size_t> nonzero;
    };
    std::vector<uint32_t> lattice_tris(3 * size_t(topo.num_faces) * n * n);
    srm_lattice_triangles(&topo, n, lattice_tris.data());
    // One level's vertices depend only on coarser ones (their predictions
    // and frames), so they are coded in blocks on up to `threads` threads;
    // the sums over a level are taken afterwards, in vertex order.
    auto code = [&](bool frame, const Progress &progress, int threads) {
        Coded out;
        const uint32_t tshift = frame ? uint32_t(o.tangent_shift) : 0u;  // vectors have none
        std::vector<int32_t> &pos = out.pos;
        pos.assign(3 * size_t(V), 0);
        std::copy(dm.positions, dm.positions + 3 * size_t(V0), pos.begin());
        // Per vertex: its vector coefficient, or its three local-frame ones at
        // C vid + c (normal, along its edge, across it).
        const uint32_t C = frame ? 3 : 1;
        std::vector<Coef> coef(size_t(C) * V);
        out.energy.assign(L, 0.0);
        out.nonzero.assign(L, 0);
        out.tangential.assign(L, 0.0);
        for (uint32_t l = 1; l <= L; ++l) {
            EdgeList edges;
            srm_for_each_edge(&topo, n, 1u << (L - l + 1), EdgeList::add, &edges);
            const uint32_t scale = srm_scale_q16(l, L, o.scaled);
            const size_t items = edges.items.size();
            std::vector<std::array<int32_t, 3>> wavelet(items);
            std::vector<double> tangential(items);
            std::vector<uint8_t> nonzeros(items), slid(items, 0);
            auto code_vertex = [&](size_t i, bool slide) {
                const EdgeList::Item &it = edges.items[i];
                int32_t pred[3], *w = wavelet[i].data();
                srm_predict(&topo, n, pos.data(), &it.p, &it.q, pred);
                // The frame a decoder derives from the coarse positions it has
                // rebuilt (section 6.2).
                uint32_t st[4];
                int32_t axes[9], got[3];
                srm_edge_stencil(&topo, n, &it.p, &it.q, st);
                srm_frame_axes(pos.data(), st, axes);
                // A vertex of the last level slides onto that frame's normal
                // through the prediction, if that is near the fitted vertex
                // (within a fifth of the coarse edge; snap_to_normal): its wavelet
                // then lies along the normal, and its parts along the surface,
                // which would move the sample but carry no shape, are zero. (At
                // coarser levels the move would pull the finer vertices' fit
                // apart.) Boundary vertices stay on the boundary, and a vertex
                // the fit moved onto a far point of the input stays there.
                double target[3];
                std::copy(&fit.targets[3 * size_t(it.vid)], &fit.targets[3 * size_t(it.vid)] + 3, target);
                slid[i] = slide && o.normal_placement && l == L && st[2] != SRM_NO_VERTEX && st[3] != SRM_NO_VERTEX &&
                          !fit.pinned[it.vid] && snap_to_normal(surface, crease, grid, step, pos.data(), st, pred, axes, target);
                for (int c = 0; c < 3; ++c) {
                    const double g = std::floor((target[c] - grid.origin[c]) / step + 0.5);
                    const double d = std::max(-double(kPositionLimit), std::min(double(kPositionLimit), g)) - pred[c];
                    w[c] = int32_t(d);
                }
                // The wavelet's values along the frame.
                double along[3];
                for (int k = 0; k < 3; ++k)
                    along[k] = (double(w[0]) * axes[3 * k] + double(w[1]) * axes[3 * k + 1] + double(w[2]) * axes[3 * k + 2]) /
                               32768.0;
                tangential[i] = along[1] * along[1] + along[2] * along[2];
                bool nonzero = false;
                if (frame) {
                    int32_t v[3];
                    for (int k = 0; k < 3; ++k) {
                        const Coef q = quantize_scalar(along[k], scale, srm_value_shift(uint32_t(k), l, L, tshift));
                        coef[3 * size_t(it.vid) + size_t(k)] = q;
                        v[k] = q.w[0];
                        nonzero = nonzero || q.mag != 0;
                    }
                    srm_frame_apply(axes, v, got);
                } else {
                    const Coef q = quantize_wavelet(w, scale, uint32_t(o.dir_bits));
                    coef[it.vid] = q;
                    std::copy(q.w, q.w + 3, got);
                    nonzero = q.mag != 0;
                }
                for (int c = 0; c < 3; ++c) {
                    const int64_t v = int64_t(pred[c]) + got[c];
                    pos[3 * size_t(it.vid) + c] = int32_t(std::max<int64_t>(-kPositionLimit, std::min<int64_t>(kPositionLimit, v)));
                }
                nonzeros[i] = nonzero;
            };
            constexpr size_t kBlock = 1024;
            parallel_for(threads, (items + kBlock - 1) / kBlock, [&](size_t b) {
                for (size_t i = b * kBlock; i < std::min(items, (b + 1) * kBlock); ++i) code_vertex(i, true);
            });
            // A slide can turn a face of the last level against the surface
            // it stands for; the vertices of such faces are coded again at
            // their fitted places (each depends only on coarser vertices, so
            // the others stay as they are), twice at most.
            if (l == L) {
                std::vector<int32_t> item_of(V, -1);
                for (size_t i = 0; i < items; ++i) item_of[edges.items[i].vid] = int32_t(i);
                for (int round = 0; round < 2; ++round) {
                    const std::vector<size_t> again = slid_on_turned(lattice_tris, fit.surface_normal, pos, item_of, slid);
                    if (again.empty()) break;
                    parallel_for(threads, (again.size() + kBlock - 1) / kBlock, [&](size_t b) {
                        for (size_t k = b * kBlock; k < std::min(again.size(), (b + 1) * kBlock); ++k)
                            code_vertex(again[k], false);
                    });
                }
            }
            for (size_t i = 0; i < items; ++i) {
                out.tangential[l - 1] += tangential[i];
                for (int c = 0; c < 3; ++c) out.energy[l - 1] += double(wavelet[i][c]) * wavelet[i][c];
                out.nonzero[l - 1] += nonzeros[i];
            }
            progress.say("level %u: %zu new vertices, %zu non-zero wavelets", l, edges.items.size(),
                         out.nonzero[l - 1]);
        }

        // 5. Segments: groups of consecutive trees (base edges), each coded as
        // one SPIHT stream over its trees; 6. layers, index parts and header
        // (container_writer.cpp).
        TreeShape shapes[2], fshapes[2];
        shapes[0].build(L, false);
        shapes[1].build(L, true);
        if (frame) {
            fshapes[0].build_frame(shapes[0], false);
            fshapes[1].build_frame(shapes[1], true);
        }
        const TreeShape *forest_shapes = frame ? fshapes : shapes;
        const size_t scratch_bytes = srm_tree_scratch_size(&shapes[0].shape, L);
        const uint32_t stride = shapes[0].shape.count;
        auto segment = [&](uint32_t G) {
            Segmented out;
            out.G = G;
            const uint32_t S = out.S = (T + G - 1) / G;
            std::vector<SegmentStream> segments(S);
            // Each segment's stream is its own: coded on up to `threads`
            // threads, 250 at a time between lines of progress.
            auto code_segment = [&](uint32_t sg) {
                const uint32_t k0 = sg * G, nt = std::min(G, T - k0);
                std::vector<uint8_t> bnd(nt), scratch(scratch_bytes);
                std::vector<uint32_t> vids(stride);
                const uint32_t fstride = C * stride;
                std::vector<const Coef *> nodes(size_t(nt) * fstride, &coef[0]);
                static const Coef zero{};
                for (uint32_t t = 0; t < nt; ++t) {
                    const uint32_t k = k0 + t;
                    bnd[t] = topo.twin[topo.edge_he[k]] < 0;
                    const srm_shape &sh = shapes[bnd[t]].shape, &fs = forest_shapes[bnd[t]].shape;
                    srm_tree_vids(&topo, k, &sh, L, scratch.data(), vids.data());
                    // A frame shape's node j is component vnode & 3 of node vnode >> 2.
                    for (uint32_t j = 0; j < fstride; ++j)
                        nodes[size_t(t) * fstride + j] =
                            j >= fs.count ? &zero
                            : frame     ? &coef[3 * size_t(vids[fs.vnode[j] >> 2]) + (fs.vnode[j] & 3u)]
                                          : &coef[vids[j]];
                }
                const Forest forest(forest_shapes, bnd);
                segments[sg] = write_segment(forest.f, L, o.scaled, frame ? 0 : uint32_t(o.dir_bits), tshift, nodes);
            };
            const auto coding = std::chrono::steady_clock::now();
            for (uint32_t first = 0; first < S; first += 250) {
                const uint32_t count = std::min<uint32_t>(250, S - first);
                parallel_for(threads, count, [&](size_t i) { code_segment(first + uint32_t(i)); });
                for (uint32_t sg = first; sg < first + count; ++sg) out.stream_bytes += segments[sg].bytes.size();
                progress.say("segments of %u trees: %u of %u coded, %zu bytes%s", G, first + count, S, out.stream_bytes,
                             time_left(coding, first + count, S).c_str());
            }
            ContainerInput ci;
            ci.base = &draco;
            ci.profile = DracoOptions().method == DracoOptions::Method::edgebreaker ? 2 : 1;
            ci.base_shift = grid.shift;
            ci.scaled = o.scaled;
            ci.levels = L;
            ci.dir_bits = uint32_t(o.dir_bits);
            ci.tangent_shift = tshift;
            ci.frame = frame;
            ci.segment_trees = G;
            ci.base_vertices = V0;
            ci.base_faces = dm.info.num_faces;
            ci.trees = T;
            ci.creases = best->bt.creases.empty() ? nullptr : &best->bt.creases;
            ci.segments = &segments;
            if (o.layer_ratio > 1) ci.layer_ratio = o.layer_ratio;
            out.file = write_container(ci, &out.layout);
            const ContainerLayout &layout = out.layout;
            progress.say("layers: %zu, head %zu bytes (header %zu, base %zu, index part 0 %zu), index %zu bytes in all (%.1f %%)",
                         layout.part_bytes.size(), layout.head, layout.header, layout.base, layout.part_bytes[0], layout.index,
                         100.0 * double(layout.index) / double(out.file.size()));
            return out;
        };
        // Every segment costs bytes of its own: its stream's contexts start
        // from even odds and learn again, and its chunks take index entries
        // and end their range codes (from 8 to 16 trees a segment, horse's
        // file is 3 % smaller and its prefixes up to 1.4 dB closer at a
        // quarter bit per vertex). Fewer segments leave a view fewer
        // choices, and the decoder holds a segment's coefficients and SPIHT
        // lists for all its trees at once: kSegmentTrees keeps that share of
        // its workspace to a few bytes per vertex at 4 levels.
        constexpr uint32_t kSegmentTrees = 16;
        static_cast<Segmented &>(out) = segment(std::max<uint32_t>(
            1, std::min<uint32_t>(o.segment_trees > 0 ? uint32_t(o.segment_trees) : kSegmentTrees, T)));
        return out;
    };
    const std::vector<double> budgets_bpv = {0.5, 1, 2, 4, 8};
    Coded coded;
    if (o.wavelets == EncodeOptions::Wavelets::best) {
        // Both forms, and the one whose prefixes come closer to the input
        // at 0.5 to 8 bits per input vertex (mean RMS surface PSNR): local
        // frames win where the fit puts most of the wavelets across the
        // surface, vectors where it cannot. A tie (no budget past the head)
        // goes to frames.
        // The two forms are coded at once when there are threads for it,
        // each with half of them, but for a large mesh, which codes them
        // one after the other with all threads.
        Coded a, b;
        if (threads > 1 && !large) {
            progress.say("wavelets in local frames and as vectors, at once");
            Progress pa = progress, pb = progress;
            pa.tag = "frames: ";
            pb.tag = "vectors: ";
            const int half = std::max(1, threads / 2);
            parallel_pair(threads, [&] { a = code(true, pa, half); }, [&] { b = code(false, pb, threads - half); });
        } else {
            progress.say("wavelets in local frames");
            a = code(true, progress, threads);
            progress.say("wavelets as vectors");
            b = code(false, progress, threads);
        }
        const size_t head = std::max(a.layout.head, b.layout.head);
        std::vector<PrefixJob> jobs;
        for (double bpv : budgets_bpv) {
            const size_t bytes = size_t(bpv * double(mesh.num_vertices()) / 8);
            if (bytes < head) continue;
            jobs.push_back({&a.file, bytes, L});
            jobs.push_back({&b.file, bytes, L});
        }
        const std::vector<double> psnr = prefix_psnrs(jobs, *in.prefix_from, threads, large, progress);
        double sa = 0, sb = 0;
        const int used = int(jobs.size() / 2);
        for (int u = 0; u < used; ++u) {
            sa += psnr[2 * size_t(u)];
            sb += psnr[2 * size_t(u) + 1];
        }
        progress.say("prefixes at %d of the budgets 0.5 to 8 bits per vertex: local frames %+.2f dB against vectors, on "
                     "average",
                     used, used ? (sa - sb) / used : 0.0);
        coded = sa >= sb ? std::move(a) : std::move(b);
        rep.frame = sa >= sb;
        for (int u = 0; u < used; ++u)
            rep.measured_prefixes.push_back({jobs[2 * size_t(u)].bytes, psnr[2 * size_t(u) + (rep.frame ? 0 : 1)]});
    } else {
        rep.frame = o.wavelets == EncodeOptions::Wavelets::frame;
        coded = code(rep.frame, progress, threads);
    }
    const std::vector<uint8_t> &file = coded.file;
    const ContainerLayout &layout = coded.layout;
    const std::vector<int32_t> &pos = coded.pos;
    const uint32_t G = coded.G, S = coded.S;
    const size_t stream_bytes = coded.stream_bytes;
    rep.wavelet_energy = coded.energy;
    rep.wavelet_tangential = coded.tangential;
    rep.tangent_shift = rep.frame ? size_t(o.tangent_shift) : 0;
    rep.wavelets_nonzero = coded.nonzero;

    // 8. The C99 decoder must rebuild exactly the mesh fitted here.
    {
        srm_info info;
        if (srm_read_header(file.data(), file.size(), &info) != SRM_OK) throw Error("internal: bad header written");
        std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, L));
        srm_decoder *dec = nullptr;
        srm_mesh out;
        srm_error e = srm_decoder_init(&dec, ws.data(), ws.size(), file.data(), file.size(), L);
        if (e == SRM_OK) e = srm_decoder_feed(dec, info.head_size, file.data() + info.head_size, size_t(info.file_size - info.head_size));
        if (e == SRM_OK) e = srm_decoder_reconstruct(dec, &out);
        if (e != SRM_OK) throw Error(std::string("internal: the container does not decode: ") + srm_error_string(e));
        if (out.num_vertices != V || std::memcmp(out.grid_positions, pos.data(), pos.size() * 4) != 0)
            throw Error("internal: the decoder rebuilds another mesh than the encoder fitted");
        Mesh sr;
        sr.positions.assign(out.positions, out.positions + 3 * size_t(out.num_vertices));
        sr.indices.assign(out.indices, out.indices + 3 * size_t(out.num_faces));
        progress.say("measuring the fit to the input");
        const Mesh basef = basef_of(grid, dm);
        const FaceChecks fid = check_faces(sr, fit.surface_normal, surface, mesh, n * n, &basef);
        rep.flipped_faces = fid.flipped;
        rep.flipped_base = fid.flipped_base;
        rep.degenerate_faces = fid.degenerate;
        rep.bbox_diagonal = bbox_diagonal(mesh);  // the fit is measured on the file kept only (encode)
        rep.faces = out.num_faces;
    }

    rep.base_vertices = V0;
    rep.crease_edges = size_t(std::count(best->bt.creases.begin(), best->bt.creases.end(), uint8_t(1)));
    rep.base_faces = dm.info.num_faces;
    rep.levels = L;
    rep.vertices = V;
    rep.trees = T;
    rep.segments = S;
    rep.segment_trees = G;
    rep.layers = layout.part_bytes.size();
    rep.chunks = layout.chunks;
    rep.file_bytes = file.size();
    rep.header_bytes = layout.header;
    rep.head_bytes = layout.head;
    rep.base_bytes = draco.size();
    rep.index_bytes = layout.index;
    rep.part0_bytes = layout.part_bytes[0];
    rep.stream_bytes = stream_bytes;
    if (o.keep_mesh) rep.grid_positions = pos;
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.say("done: %zu bytes (head %zu, index %zu, streams %zu)", rep.file_bytes, rep.head_bytes, rep.index_bytes,
                 rep.stream_bytes);
    if (report) *report = rep;
    return file;
}

// The PSNR of the first `bytes` of r's file if it was measured already
// (the same decode and samples give the same value), else null.
static const double *measured_at(const EncodeReport &r, size_t bytes) {
    for (const std::pair<size_t, double> &m : r.measured_prefixes)
        if (m.first == bytes) return &m.second;
    return nullptr;
}

// The mean RMS surface PSNR of two containers' prefixes at 0.5 to 8 bits
// per input vertex, over the budgets both heads fit in; false if none.
static bool compare_prefixes(const std::vector<uint8_t> &fa, EncodeReport &a, const std::vector<uint8_t> &fb,
                             EncodeReport &b, const InputContext &in, const EncodeOptions &o, double *mean_a,
                             double *mean_b, int *used) {
    const Mesh &mesh = in.mesh;
    const size_t head = std::max(a.head_bytes, b.head_bytes);
    // Each file's PSNR at each budget: one measured already (the choice of
    // the wavelets' form, or an earlier comparison: the same decode and
    // samples, so the same value) is taken as it is, the others measured.
    std::vector<size_t> budgets;
    for (double bpv : {0.5, 1.0, 2.0, 4.0, 8.0}) {
        const size_t bytes = size_t(bpv * double(mesh.num_vertices()) / 8);
        if (bytes >= head) budgets.push_back(bytes);
    }
    *used = int(budgets.size());
    if (*used == 0) {
        *mean_a = *mean_b = 0;
        return false;
    }
    EncodeReport *const r[2] = {&a, &b};
    const std::vector<uint8_t> *const f[2] = {&fa, &fb};
    std::vector<double> psnr(2 * budgets.size(), 0.0);
    std::vector<PrefixJob> jobs;
    std::vector<size_t> job_of;  // index into psnr of each job
    for (size_t u = 0; u < budgets.size(); ++u)
        for (int k = 0; k < 2; ++k) {
            if (const double *known = measured_at(*r[k], budgets[u])) {
                psnr[2 * u + size_t(k)] = *known;
            } else {
                jobs.push_back({f[k], budgets[u], uint32_t(r[k]->levels)});
                job_of.push_back(2 * u + size_t(k));
            }
        }
    if (!jobs.empty()) {
        const std::vector<double> measured = prefix_psnrs(jobs, *in.prefix_from, resolve_threads(o.threads),
                                                          std::max(a.faces, b.faces) > kLargeFaces, Progress{o});
        for (size_t j = 0; j < jobs.size(); ++j) {
            psnr[job_of[j]] = measured[j];
            r[job_of[j] % 2]->measured_prefixes.push_back({jobs[j].bytes, measured[j]});
        }
    }
    double sa = 0, sb = 0;
    for (size_t u = 0; u < budgets.size(); ++u) {
        sa += psnr[2 * u];
        sb += psnr[2 * u + 1];
    }
    *mean_a = sa / *used;
    *mean_b = sb / *used;
    return true;
}

// Of two codings of the input, keeps in (fa, a) the one whose prefixes come
// closer (compare_prefixes); the progress line names the second (what_b)
// against the first (what_a).
static void keep_closer(std::vector<uint8_t> &fa, EncodeReport &a, std::vector<uint8_t> &fb, EncodeReport &b,
                        const InputContext &in, const EncodeOptions &o, const Progress &progress,
                        const std::string &what_b, const std::string &what_a) {
    double sa, sb;
    int used;
    if (!compare_prefixes(fa, a, fb, b, in, o, &sa, &sb, &used)) return;
    progress.say("prefixes at %d of the budgets 0.5 to 8 bits per vertex: %s %+.2f dB against %s, on average", used,
                 what_b.c_str(), sb - sa, what_a.c_str());
    if (sb > sa) {
        a = std::move(b);
        fa = std::move(fb);
    }
}

// The measured prefixes of a file for mean_log2_bytes_ratio: its head, the
// budgets of a quarter bit per input vertex and each doubling of it that
// the file holds past its head, and the whole file.
static std::vector<RatePoint> prefix_curve(const std::vector<uint8_t> &f, const EncodeReport &r, const InputContext &in,
                                           const EncodeOptions &o, const Progress &progress) {
    const Mesh &mesh = in.mesh;
    std::vector<size_t> lengths{r.head_bytes};
    for (double bpv = 0.25;; bpv *= 2) {
        const size_t bytes = size_t(bpv * double(mesh.num_vertices()) / 8);
        if (bytes >= f.size()) break;
        if (bytes > r.head_bytes) lengths.push_back(bytes);
    }
    lengths.push_back(f.size());
    // Prefixes the encoder measured already (the same decode and samples,
    // so the same PSNR) are not measured again.
    std::vector<RatePoint> c;
    std::vector<PrefixJob> jobs;
    for (size_t bytes : lengths) {
        if (const double *known = measured_at(r, bytes))
            c.push_back({double(bytes), *known});
        else
            jobs.push_back({&f, bytes, uint32_t(r.levels)});
    }
    const std::vector<double> psnr =
        prefix_psnrs(jobs, *in.prefix_from, resolve_threads(o.threads), r.faces > kLargeFaces, progress);
    for (size_t i = 0; i < jobs.size(); ++i) c.push_back({double(jobs[i].bytes), psnr[i]});
    std::sort(c.begin(), c.end(), [](const RatePoint &x, const RatePoint &y) { return x.bytes < y.bytes; });
    return c;
}

// With the levels left to the encoder, they are added to reach the fit
// target; where that makes the finest level four times the input's faces
// or more, the lattice samples the input more finely than the input has
// detail, and a level fewer (still at least the input's faces) can give
// more per byte at every rate but the highest: both are coded over the
// same base, and the one whose prefixes come closer to the input at 0.5 to
// 8 bits per input vertex is kept (mean RMS surface PSNR, as for the form
// of the wavelets). The file of a level fewer takes the first one's form of
// the wavelets, as the larger bases do (below): the form follows from the
// input's shape, and its choice would measure both forms' prefixes again.
// With within_4x, the levels stop short of four times the input's faces,
// and no level fewer is weighed (encode_creases' file without creases).
static std::vector<uint8_t> encode_levels(const Mesh &input, const EncodeOptions &o, EncodeReport *report,
                                          EncodeMemos *memos, bool within_4x = false) {
    const auto t0 = std::chrono::steady_clock::now();
    EncodeReport a;
    EncodeMemo &memo = *memos->of(o);
    std::vector<uint8_t> fa = encode_once(input, o, &a, &memo, within_4x);
    if (o.level_choice && o.levels == 0 && a.levels >= 2 && a.faces >= 4 * a.input_faces) {
        Progress progress{o};
        progress.say("%zu faces at %zu levels, %.1f times the input's: again with %zu levels", a.faces, a.levels,
                     double(a.faces) / double(a.input_faces), a.levels - 1);
        EncodeOptions o2 = o;
        o2.levels = int(a.levels) - 1;
        o2.base_faces = int(a.base_faces);
        if (o.wavelets == EncodeOptions::Wavelets::best)
            o2.wavelets = a.frame ? EncodeOptions::Wavelets::frame : EncodeOptions::Wavelets::vector;
        EncodeReport b;
        std::vector<uint8_t> fb = encode_once(input, o2, &b, &memo);
        if (b.base_faces == a.base_faces)
            keep_closer(fa, a, fb, b, memos->input(input), o, progress, std::to_string(b.levels) + " levels",
                        std::to_string(a.levels));
    }
    a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (report) *report = std::move(a);
    return fa;
}

// Creases kept as base edges give a larger base (a head of more bytes) and
// sharp edges from the first levels on; whether that buys more per byte
// than a smaller base whose wavelets round the creases off depends on the
// mesh, so where it has creases both are coded and compared as above.
// The file without them is coded with its levels short of four times the
// input's faces (where encode_levels would code a level fewer as well),
// and is compared as it is: the level more is the ceiling's to weigh, in
// encode(), for whichever file is kept. Its smaller base wants more levels
// for the same fit, and on fandisk (18 base faces against 62) the sixth
// level, 5.7 times the input's faces, and the fifth coded beside it were
// 45 % of the encode's instructions, for a file that lost by 0.85 dB (the
// fifth alone loses by 1.92).
namespace {

// A progress callback that puts a tag after the time of each line.
struct TaggedProgress {
    const EncodeOptions *o;
    const char *tag;
    static void say(void *ctx, const char *line) {
        const TaggedProgress &t = *static_cast<TaggedProgress *>(ctx);
        const char *text = std::strstr(line, "] ");
        const size_t at = text ? size_t(text - line) + 2 : 0;
        const std::string tagged = std::string(line, at) + t.tag + (line + at);
        t.o->progress(t.o->progress_ctx, tagged.c_str());
    }
};


}  // namespace

static std::vector<uint8_t> encode_creases(const Mesh &input, const EncodeOptions &o, EncodeReport *report,
                                           EncodeMemos *memos) {
    if (o.creases != EncodeOptions::Creases::best) return encode_levels(input, o, report, memos);
    const auto t0 = std::chrono::steady_clock::now();
    const int threads = resolve_threads(o.threads);
    EncodeOptions ok = o;
    ok.creases = EncodeOptions::Creases::keep;
    EncodeOptions oi = o;
    oi.creases = EncodeOptions::Creases::ignore;
    EncodeReport a, b;
    std::vector<uint8_t> fa, fb;
    // With threads to spare and creases in the input, the file without
    // them is coded at the same time as the one with them (each with half
    // the threads), on the chance that it is wanted: it is whenever the
    // base keeps a crease edge. Coded at once or after, it is the same file.
    // (Not for large inputs, whose two encodes would need twice the memory.)
    bool have_b = false;
    if (threads > 1 && 4 * input.num_faces() <= kLargeFaces && memos->input_has_creases) {
        Progress{o}.say("creases in the input: coding the files with and without them at once");
        TaggedProgress tk{&o, "with creases: "}, ti{&o, "without creases: "};
        if (o.progress) {
            ok.progress = oi.progress = TaggedProgress::say;
            ok.progress_ctx = &tk;
            oi.progress_ctx = &ti;
        }
        ok.threads = std::max(1, threads / 2);
        oi.threads = threads - ok.threads;
        std::exception_ptr b_failed;
        parallel_pair(
            threads, [&] { fa = encode_levels(input, ok, &a, memos); },
            [&] {
                try {
                    fb = encode_levels(input, oi, &b, memos, true);
                } catch (...) {
                    b_failed = std::current_exception();
                }
            });
        // Wanted only when the kept file has crease edges, as below.
        if (b_failed && a.crease_edges > 0) std::rethrow_exception(b_failed);
        have_b = !b_failed;
        oi = o;
        oi.creases = EncodeOptions::Creases::ignore;
    } else {
        fa = encode_levels(input, ok, &a, memos);
    }
    if (a.crease_edges > 0) {
        Progress progress{o};
        // The file without creases takes the form of the wavelets that the
        // file with them chose, as the larger bases and a level fewer do,
        // rather than coding and measuring both forms again. One coded at
        // once in the other form is coded again in this one (on the shared
        // meshes, fandisk's, both choose local frames).
        if (o.wavelets == EncodeOptions::Wavelets::best) {
            oi.wavelets = a.frame ? EncodeOptions::Wavelets::frame : EncodeOptions::Wavelets::vector;
            if (have_b && b.frame != a.frame) {
                progress.say("the file without creases in the other form of the wavelets: again in the form with them");
                have_b = false;
            }
        }
        if (!have_b) {
            progress.say("%zu base edges on creases: again without them", a.crease_edges);
            fb = encode_levels(input, oi, &b, memos, true);
        }
        keep_closer(fa, a, fb, b, memos->input(input), o, progress, "without creases", "with them");
    }
    a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (report) *report = std::move(a);
    return fa;
}

// o with the form of the wavelets and the crease lines that the file of
// report a chose, where o left them to the encoder.
static EncodeOptions as_chosen(const EncodeOptions &o, const EncodeReport &a) {
    EncodeOptions o2 = o;
    if (o.wavelets == EncodeOptions::Wavelets::best)
        o2.wavelets = a.frame ? EncodeOptions::Wavelets::frame : EncodeOptions::Wavelets::vector;
    if (o.creases == EncodeOptions::Creases::best)
        o2.creases = a.crease_edges > 0 ? EncodeOptions::Creases::keep : EncodeOptions::Creases::ignore;
    return o2;
}

// A base whose gain over the one before is under 1 % is kept, but no larger
// one is coded: each doubling has gained less than the one before on the
// shared meshes (fandisk -19.3 % then +11.2, spot -28.9 then +12.5,
// rocker-arm -0.5 then +12.4, Duck -0.4 then +1.4), so where the last
// gained about nothing the next is expected to lose, and a gain of 1 % is
// about the spread of the measure itself (prefixes' PSNRs vary by 0.04 to
// 0.09 dB over seeds, where a doubling of the bytes gives 5 to 9 dB). On
// rocker-arm that spares the 264-face base, about a sixth of its encode.
constexpr double kLeastBaseGain = -0.0145;  // log2(0.99)

// The head's budget fixes the base, but a larger base can follow more of
// the shape with its own edges (a CAD part's many creases, where the
// wavelets over a coarse one only round them off) and give more per byte
// from a little above its head on. So with the base left to the encoder,
// bases of twice the faces are coded, up to the old cap (input faces / 32
// within 64..512), while each comes out ahead of the one before; ahead is
// fewer bytes, on average, for each distance to the input from the lower
// head's to the lower of the two files' best (mean_log2_bytes_ratio, over
// the prefixes at the head, every doubling of the bits per input vertex
// from a quarter, and the whole file). A larger head costs its bytes at
// every quality below the one it gives alone, so the low rates it gives up
// count against it. The doubling stops after a base that gains under 1 % (kLeastBaseGain).
std::vector<uint8_t> encode(const Mesh &input, const EncodeOptions &o, EncodeReport *report) {
    const auto t0 = std::chrono::steady_clock::now();
    const Progress progress{o};
    EncodeReport a;
    EncodeMemos memos;
    memos.input_has_creases = has_creases(input);
    std::vector<uint8_t> fa = encode_creases(input, o, &a, &memos);
    const bool alternatives =
        (o.base_choice && o.base_faces == 0) || o.single_rate_check || (o.level_choice && o.levels == 0);
    const InputContext &in = memos.input(input);  // made by the encode above
    const Mesh &mesh = in.mesh;
    // The report's fit, of the file kept alone: its full-rate mesh against
    // the input (encode_once measures none of the alternatives).
    auto finish = [&]() {
        if (o.measure_fit) {
            progress.say("measuring the fit to the input");
            const SurfaceDistance fit = DistanceFrom(mesh, kReportSamples, kReportSeed, in.index.get())
                                            .to(decode_full(fa, uint32_t(a.levels)), resolve_threads(o.threads));
            a.fit_rms = fit.rms;
            a.fit_hausdorff = fit.hausdorff;
            a.fit_psnr = fit.psnr_rms;
            a.fit_psnr_hausdorff = fit.psnr_hausdorff;
            progress.say("fit to the input: %.1f dB RMS, %.1f dB Hausdorff", a.fit_psnr, a.fit_psnr_hausdorff);
        } else {
            a.fit_rms = a.fit_hausdorff = a.fit_psnr = a.fit_psnr_hausdorff = std::nan("");
        }
        a.seconds = seconds_since(t0);
        if (report) *report = std::move(a);
    };
    if (!alternatives) {
        finish();
        return fa;
    }
    std::vector<RatePoint> ca;
    if (o.base_choice && o.base_faces == 0) {
        const size_t cap = std::max<size_t>(64, std::min<size_t>(512, mesh.num_faces() / 32));
        for (size_t more = 2 * a.base_faces; more <= std::min(cap, mesh.num_faces()); more = 2 * a.base_faces) {
            progress.say("a base of %zu faces: again with %zu", a.base_faces, more);
            // What the first file chose between, the larger bases take as
            // chosen: the form of the wavelets and the crease lines follow
            // from the input's shape more than from the base's size, and
            // each larger base is kept only if it comes out ahead anyway.
            EncodeOptions o2 = as_chosen(o, a);
            o2.base_faces = int(more);
            EncodeReport b;
            std::vector<uint8_t> fb;
            try {
                fb = encode_creases(input, o2, &b, &memos);
            } catch (const Error &err) {  // the file made stands
                progress.say("note: a base of %zu faces fails (%s); keeping the file made", more, err.what());
                break;
            }
            if (b.base_faces <= a.base_faces) break;  // the simplifier stopped short
            if (ca.empty()) ca = prefix_curve(fa, a, in, o, progress);
            std::vector<RatePoint> cb = prefix_curve(fb, b, in, o, progress);
            double from, to;
            const double r = mean_log2_bytes_ratio(ca, cb, &from, &to);
            progress.say("a base of %zu faces against %zu: %+.1f %% bytes for the same distance, %.1f to %.1f dB",
                         b.base_faces, a.base_faces, 100 * (std::exp2(r) - 1), from, to);
            if (!(r < 0)) break;
            a = std::move(b);
            fa = std::move(fb);
            ca = std::move(cb);
            if (r > kLeastBaseGain) {
                progress.say("a gain under 1 %%: no larger base");
                break;
            }
        }
    }
    // A higher ceiling: the levels were added to reach the fit target, not
    // the input's detail, so where the fit stops short of the ceiling, one
    // level more over the same base is coded (within the level loop's
    // limits) and kept where it comes out ahead as a larger base must:
    // fewer bytes for the same distances, on average, up to the lower of the
    // two files' best. On armadillo and bunny (fits of 75.7 and 80.0 dB at
    // 4 levels) a fifth level lifted the margin over the peers by 1.3 to
    // 3.3 dB at 8 bits per input vertex and 4.4 to 6.3 at 16, and by 0 to
    // 0.7 dB below. A fit at the default ceiling, 85 dB RMS, or above is
    // not coded again, for the encode's time: on horse (85.5 dB) a fifth
    // level gained 0 to 1.0 dB from 0.25 to 8 bits per vertex and 3.1 at
    // 16, for 2.3 times the encode.
    // A lattice finer than the grid rounds faces flat or turns them, which
    // the surface distance hardly sees and a render shows: a level more
    // that does so to more faces than the first file, by more than one in a
    // thousand of its own, is not kept (camelhead: 19,093 of 339,968 faces
    // at 6 levels, 2,386 of 84,992 at 5). Each face the first file turns or
    // flattens leaves about four such among its children (camelhead eight,
    // bunny from 4 to 5 levels five and a half), so where that alone would
    // pass the limit the level is not coded at all (camelhead: 11 of 24 s
    // on one core); the other shared meshes' first files turn or flatten
    // 0.02 % of their faces or fewer, against 0.13 % for this.
    const size_t more_faces = 4 * a.faces, bad_a = a.flipped_faces + a.degenerate_faces;
    const bool level_more = o.level_choice && o.levels == 0 && a.remesh_psnr < o.ceiling_db && a.levels < 6 &&
                            more_faces <= (size_t(1) << 21) && more_faces <= 16 * a.input_faces;
    const bool grid_bound = 4 * bad_a > bad_a + more_faces / 1000;
    if (level_more && grid_bound)
        progress.say("a fit of %.1f dB at %zu levels, but %zu faces turned or flattened at full rate: no level more",
                     a.remesh_psnr, a.levels, bad_a);
    if (level_more && !grid_bound) {
        progress.say("a fit of %.1f dB at %zu levels: again with %zu", a.remesh_psnr, a.levels, a.levels + 1);
        EncodeOptions o2 = as_chosen(o, a);
        o2.levels = int(a.levels) + 1;
        o2.base_faces = int(a.base_faces);
        EncodeReport b;
        std::vector<uint8_t> fb;
        bool made = true;
        try {
            fb = encode_creases(input, o2, &b, &memos);
        } catch (const Error &err) {  // the file made stands
            progress.say("note: %zu levels fail (%s); keeping the file made", a.levels + 1, err.what());
            made = false;
        }
        // The limit above, on the level as coded.
        const size_t bad_b = b.flipped_faces + b.degenerate_faces;
        if (made && bad_b > bad_a + b.faces / 1000) {
            progress.say("%zu levels turn or flatten %zu faces at full rate, %zu levels %zu: keeping %zu", b.levels, bad_b,
                         a.levels, bad_a, a.levels);
            made = false;
        }
        if (made && b.base_faces == a.base_faces && b.levels == a.levels + 1) {
            if (ca.empty()) ca = prefix_curve(fa, a, in, o, progress);
            std::vector<RatePoint> cb = prefix_curve(fb, b, in, o, progress);
            double from, to;
            const double r = mean_log2_bytes_ratio(ca, cb, &from, &to);
            progress.say("%zu levels against %zu: %+.1f %% bytes for the same distance, %.1f to %.1f dB", b.levels,
                         a.levels, 100 * (std::exp2(r) - 1), from, to);
            if (r < 0) {
                a = std::move(b);
                fa = std::move(fb);
                ca = std::move(cb);
            }
        }
    }
    if (o.single_rate_check) {
        if (ca.empty()) ca = prefix_curve(fa, a, in, o, progress);
        a.single_rate_better = true;
        const DistanceFrom &from = *in.prefix_from;
        // libdraco orders the faces alike at every quantization (its
        // connectivity coding does not see the positions), so each decoded
        // mesh after the first whose faces are the same takes the index
        // refitted in place, as the prefixes of a large mesh do.
        std::unique_ptr<SurfaceIndex> sr_index;
        std::vector<uint32_t> sr_faces;
        for (int bits = 8; bits <= 16; bits += 2) {
            DracoOptions d;  // about as the draco_encoder command codes a mesh by default
            d.quantization_bits = bits;
            d.speed = 3;
            d.traversal = DracoOptions::Traversal::valence;
            d.prediction = DracoOptions::Prediction::multi_parallelogram;
            const std::vector<uint8_t> stream = encode_draco(mesh, d);
            const DracoReference r = decode_draco_reference(stream);
            Mesh m;
            m.positions = r.positions;
            m.indices = r.indices;
            EncodeReport::SingleRate p;
            p.bits = bits;
            p.bytes = stream.size();
            if (sr_index && m.indices == sr_faces) {
                sr_index->refit(m);
            } else {
                sr_index.reset();  // one index at a time
                sr_index = std::make_unique<SurfaceIndex>(m);
                sr_faces = m.indices;
            }
            p.psnr = from.to(m, *sr_index, resolve_threads(o.threads)).psnr_rms;
            p.container_bytes = bytes_for(ca, p.psnr);
            if (p.container_bytes > 0 && p.container_bytes <= double(p.bytes)) a.single_rate_better = false;
            progress.say("libdraco single-rate at %d bits: %zu bytes, %.1f dB; the container's prefixes need %.0f bytes "
                         "for as close",
                         bits, p.bytes, p.psnr, p.container_bytes);
            a.single_rate.push_back(p);
        }
    }
    finish();
    return fa;
}

Mesh decode_full(const std::vector<uint8_t> &container, uint32_t level) {
    srm_info info;
    srm_error e = srm_read_header(container.data(), container.size(), &info);
    if (e != SRM_OK) throw Error(std::string("not a container: ") + srm_error_string(e));
    std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, level));
    if (ws.empty()) throw Error("level out of range or mesh too large");
    srm_decoder *dec = nullptr;
    srm_mesh out;
    e = srm_decoder_init(&dec, ws.data(), ws.size(), container.data(), container.size(), level);
    uint64_t taken = 0;
    if (e == SRM_OK)
        e = srm_decoder_feed_stream(dec, info.head_size, container.data() + info.head_size,
                                    container.size() - size_t(info.head_size), &taken);
    if (e == SRM_OK) e = srm_decoder_reconstruct(dec, &out);
    if (e != SRM_OK) throw Error(std::string("decode: ") + srm_error_string(e));
    Mesh m;
    m.positions.assign(out.positions, out.positions + 3 * size_t(out.num_vertices));
    m.indices.assign(out.indices, out.indices + 3 * size_t(out.num_faces));
    return m;
}

}  // namespace srm
