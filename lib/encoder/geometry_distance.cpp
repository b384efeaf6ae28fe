// geometry_distance.cpp - sampled symmetric distance between two surfaces,
// the error measure the rate-distortion choices are judged by.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>

#include "geometry_internal.hpp"
#include "parallel.hpp"

namespace srm {

double bbox_diagonal(const Mesh &m) {
    const size_t n = m.num_vertices();
    if (n == 0) return 0;
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = m.positions[k];
    for (size_t i = 1; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], static_cast<double>(m.positions[3 * i + k]));
            hi[k] = std::max(hi[k], static_cast<double>(m.positions[3 * i + k]));
        }
    return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

namespace {

// A double in [0, 1) from two draws, as in the reference mt19937 code:
// std::uniform_real_distribution differs between standard libraries, and
// samples must not.
double uniform(std::mt19937 &rng) {
    const uint32_t a = static_cast<uint32_t>(rng() >> 5), b = static_cast<uint32_t>(rng() >> 6);
    return (a * 67108864.0 + b) / 9007199254740992.0;
}

// Every vertex a face uses (unless `sampling` is area and some face has
// area: a surface of none has its vertices alone), then `count` points
// uniform by area. *rms_from: the first the RMS pools (past the vertices
// for area_with_vertex_max where there are area points, else 0).
std::vector<double> samples(const Mesh &m, size_t count, std::mt19937 &rng, Sampling sampling, size_t *rms_from) {
    std::vector<double> cumulative(m.num_faces());
    double total = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const float *a = &m.positions[3 * m.indices[3 * f]], *b = &m.positions[3 * m.indices[3 * f + 1]],
                    *c = &m.positions[3 * m.indices[3 * f + 2]];
        double u[3], w[3];
        for (int k = 0; k < 3; ++k) {
            u[k] = static_cast<double>(b[k]) - a[k];
            w[k] = static_cast<double>(c[k]) - a[k];
        }
        const double n0 = u[1] * w[2] - u[2] * w[1], n1 = u[2] * w[0] - u[0] * w[2], n2 = u[0] * w[1] - u[1] * w[0];
        total += std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
        cumulative[f] = total;
    }
    std::vector<double> out;
    if (sampling != Sampling::area || !(total > 0)) {
        std::vector<uint8_t> used(m.num_vertices(), 0);
        for (uint32_t i : m.indices) used[i] = 1;
        for (size_t v = 0; v < m.num_vertices(); ++v)
            if (used[v]) out.insert(out.end(), &m.positions[3 * v], &m.positions[3 * v] + 3);
    }
    *rms_from = sampling == Sampling::area_with_vertex_max && total > 0 ? out.size() / 3 : 0;
    if (!(total > 0)) return out;  // nothing has area: the vertices are all there is
    out.reserve(out.size() + 3 * count);
    // The face of a pick is the first whose cumulative area exceeds it
    // (upper_bound), searched among those of its bucket of the range and
    // the buckets either side: the pick lies between the bounds of those
    // three whatever the rounding of its bucket's number, so the face is
    // the one a search of every face finds, without its mispredicted
    // branches (two thirds of the sampling's time).
    const size_t nf = cumulative.size(), buckets = nf;
    const double scale = double(buckets) / total;
    std::vector<uint32_t> first_above(buckets + 1);  // upper_bound of each bucket's lower bound
    for (size_t b = 0, f = 0; b <= buckets; ++b) {
        const double edge = double(b) / scale;
        while (f < nf && cumulative[f] <= edge) ++f;
        first_above[b] = uint32_t(f);
    }
    for (size_t s = 0; s < count; ++s) {
        const double pick = uniform(rng) * total;
        const size_t b = std::min(buckets - 1, static_cast<size_t>(pick * scale));
        const auto lo = cumulative.begin() + first_above[b > 0 ? b - 1 : 0],
                   hi = cumulative.begin() + first_above[std::min(buckets, b + 2)];
        const size_t f = std::min(static_cast<size_t>(std::upper_bound(lo, hi, pick) - cumulative.begin()), nf - 1);
        // sqrt makes the point uniform over the triangle, not bunched at a corner.
        const double r = std::sqrt(uniform(rng)), t = uniform(rng);
        const double wa = 1 - r, wb = r * (1 - t), wc = r * t;
        for (int k = 0; k < 3; ++k)
            out.push_back(wa * m.positions[3 * m.indices[3 * f] + k] + wb * m.positions[3 * m.indices[3 * f + 1] + k] +
                          wc * m.positions[3 * m.indices[3 * f + 2] + k]);
    }
    return out;
}

struct OneSided {
    double sum2 = 0, max = 0;
    size_t n = 0;
};

// Samples drawn by area come in no spatial order, so the queries go in the
// order of the points' Morton codes (on a 2^21 grid over their box), each
// searched from the triangle the one before found: neighbours' closest
// points are near each other, and the first guess prunes most of the tree.
// Each distance is the same whatever the order, and the sums stay in
// sample order.
std::vector<uint32_t> spatial_order(const std::vector<double> &points) {
    const size_t n = points.size() / 3;
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = n ? points[k] : 0;
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], points[3 * i + k]), hi[k] = std::max(hi[k], points[3 * i + k]);
    const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    const double scale = extent > 0 ? 2097151.0 / extent : 0;
    // Every third bit of a 21-bit coordinate, from bit 0 up.
    auto spread = [](uint64_t x) {
        x &= 0x1fffff;
        x = (x | x << 32) & 0x1f00000000ffffULL;
        x = (x | x << 16) & 0x1f0000ff0000ffULL;
        x = (x | x << 8) & 0x100f00f00f00f00fULL;
        x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
        x = (x | x << 2) & 0x1249249249249249ULL;
        return x;
    };
    std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
    for (size_t i = 0; i < n; ++i) {
        uint64_t key = 0;
        for (int k = 0; k < 3; ++k)
            key |= spread(static_cast<uint64_t>((points[3 * i + k] - lo[k]) * scale)) << k;
        keyed[i] = {key, static_cast<uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<uint32_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
    return order;
}

// Points in the order of spatial_order, with that order: the queries read
// them in sequence rather than all over the sample array.
struct SortedPoints {
    std::vector<double> xyz;
    std::vector<uint32_t> order;
    size_t rms_from = 0;  // in sample order, the first the RMS pools
};

SortedPoints sorted_points(const std::vector<double> &points, size_t rms_from) {
    SortedPoints s;
    s.rms_from = rms_from;
    s.order = spatial_order(points);
    s.xyz.resize(points.size());
    for (size_t j = 0; j < s.order.size(); ++j) std::copy_n(&points[3 * size_t(s.order[j])], 3, &s.xyz[3 * j]);
    return s;
}

// The closest-point queries run in blocks of that order on up to `threads`
// threads; the sum is taken afterwards, in sample order, as on one thread.
// The maximum is over every point, the sum and its count over those from
// points.rms_from on.
OneSided one_sided(const SortedPoints &points, const SurfaceIndex &to, double rounding, int threads) {
    OneSided r;
    const size_t n = points.order.size();
    std::vector<double> sorted_d2(n);
    constexpr size_t kBlock = 4096;
    parallel_for(threads, (n + kBlock - 1) / kBlock, [&](size_t b) {
        uint32_t hint = 0;
        for (size_t j = b * kBlock; j < std::min(n, (b + 1) * kBlock); ++j)
            sorted_d2[j] = to.closest_dist2(&points.xyz[3 * j], &hint);
    });
    std::vector<double> d2(n);
    for (size_t j = 0; j < n; ++j) d2[points.order[j]] = sorted_d2[j];
    r.n = n - points.rms_from;
    for (size_t i = 0; i < n; ++i) {
        const double e = d2[i] < rounding * rounding ? 0 : d2[i];
        if (i >= points.rms_from) r.sum2 += e;
        r.max = std::max(r.max, e);
    }
    r.max = std::sqrt(r.max);
    return r;
}

double psnr(double diag, double x) {
    return x == 0 ? std::numeric_limits<double>::infinity() : 20 * std::log10(diag / x);
}

// The checks of the second mesh, once the first's indices are checked: its
// indices, then that both have faces.
void check_second(const Mesh &a, const Mesh &b) {
    geom::check_mesh(b, "surface distance, second mesh");
    if (a.num_faces() == 0 || b.num_faces() == 0)
        throw Error(std::string("surface distance: the ") + (a.num_faces() == 0 ? "first" : "second") +
                    " mesh has no faces");
}

double largest_magnitude(const Mesh &m) {
    double scale = 0;
    for (float x : m.positions) scale = std::max(scale, std::abs(static_cast<double>(x)));
    return scale;
}

}  // namespace

struct DistanceFrom::Samples {
    SortedPoints points;
    std::mt19937 rng;  // as it is after drawing them
};

DistanceFrom::DistanceFrom(const Mesh &a, size_t samples_per_mesh, uint32_t seed, const SurfaceIndex *index_a,
                           Sampling sampling)
    : a_(a), count_(samples_per_mesh), sampling_(sampling) {
    geom::check_mesh(a, "surface distance, first mesh");
    samples_ = std::make_unique<Samples>();
    samples_->rng.seed(seed);
    size_t rms_from = 0;
    const std::vector<double> points = samples(a, samples_per_mesh, samples_->rng, sampling, &rms_from);
    samples_->points = sorted_points(points, rms_from);
    if (!index_a) {
        own_index_ = std::make_unique<SurfaceIndex>(a);
        index_a = own_index_.get();
    }
    index_ = index_a;
    scale_ = largest_magnitude(a);
    diag_ = bbox_diagonal(a);
}

DistanceFrom::~DistanceFrom() = default;

SurfaceDistance DistanceFrom::to(const Mesh &b, int threads) const {
    check_second(a_, b);
    return to(b, SurfaceIndex(b), threads);
}

SurfaceDistance DistanceFrom::to(const Mesh &b, const SurfaceIndex &index_b, int threads) const {
    check_second(a_, b);
    std::mt19937 rng = samples_->rng;
    size_t rms_from = 0;
    const std::vector<double> points = samples(b, count_, rng, sampling_, &rms_from);
    const SortedPoints on_b = sorted_points(points, rms_from);
    // Samples are built in double from float corners and the closest point
    // is found in double again, so a sample on the other surface is
    // typically some 1e-16 of the coordinates off it. Distances that small
    // are that rounding (the inputs themselves only hold 6e-8), and they
    // count as zero: a mesh is at distance 0 from itself.
    const double rounding = 1e-12 * std::max(scale_, largest_magnitude(b));
    const OneSided ab = one_sided(samples_->points, index_b, rounding, threads);
    const OneSided ba = one_sided(on_b, *index_, rounding, threads);
    SurfaceDistance d;
    d.samples = ab.n + ba.n;
    d.rms_ab = std::sqrt(ab.sum2 / static_cast<double>(ab.n));
    d.rms_ba = std::sqrt(ba.sum2 / static_cast<double>(ba.n));
    d.rms = std::sqrt((ab.sum2 + ba.sum2) / static_cast<double>(d.samples));
    d.hausdorff = std::max(ab.max, ba.max);
    d.diag = diag_;
    d.psnr_rms = psnr(d.diag, d.rms);
    d.psnr_hausdorff = psnr(d.diag, d.hausdorff);
    return d;
}

SurfaceDistance surface_distance(const Mesh &a, const Mesh &b, size_t samples_per_mesh, uint32_t seed, int threads,
                                 const SurfaceIndex *index_a, Sampling sampling) {
    // Checked before a's samples are drawn, in the order the measurement
    // itself checks: a's indices, then b's, then that both have faces.
    geom::check_mesh(a, "surface distance, first mesh");
    check_second(a, b);
    return DistanceFrom(a, samples_per_mesh, seed, index_a, sampling).to(b, threads);
}

}  // namespace srm
