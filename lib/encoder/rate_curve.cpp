// rate_curve.cpp - see rate_curve.hpp.
#include "rate_curve.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace {

// An exact copy has an infinite PSNR; above this, PSNRs count as this (no
// grid comes near it), so that the curves stay finite.
constexpr double kExact = 200;

std::vector<RatePoint> rising(std::vector<RatePoint> c) {
    std::sort(c.begin(), c.end(), [](const RatePoint &x, const RatePoint &y) { return x.bytes < y.bytes; });
    for (size_t i = 0; i < c.size(); ++i) {
        c[i].psnr = std::min(c[i].psnr, kExact);
        if (i > 0) c[i].psnr = std::max(c[i].psnr, c[i - 1].psnr);
    }
    return c;
}

double best(const std::vector<RatePoint> &c) {
    double q = -HUGE_VAL;
    for (const RatePoint &p : c) q = std::max(q, p.psnr);
    return q;
}

double bytes_on_rising(const std::vector<RatePoint> &c, double psnr) {
    if (c.empty() || psnr > c.back().psnr) return 0;
    if (psnr <= c[0].psnr) return c[0].bytes;
    size_t i = 1;
    while (c[i].psnr < psnr) ++i;  // c[i - 1].psnr < psnr <= c[i].psnr
    // A point's own PSNR gives its own bytes, not exp2(log2()) of them,
    // which may round past them (past the whole file, at its end).
    if (psnr == c[i].psnr) return c[i].bytes;
    const double t = (psnr - c[i - 1].psnr) / (c[i].psnr - c[i - 1].psnr);
    return std::exp2((1 - t) * std::log2(c[i - 1].bytes) + t * std::log2(c[i].bytes));
}

}  // namespace

double bytes_for(const std::vector<RatePoint> &curve, double psnr) {
    return bytes_on_rising(rising(curve), std::min(psnr, kExact));
}

double mean_log2_bytes_ratio(const std::vector<RatePoint> &a, const std::vector<RatePoint> &b, double *from,
                             double *to) {
    const std::vector<RatePoint> ra = rising(a), rb = rising(b);
    double lo = 0, hi = 0, sum = 0;
    if (!ra.empty() && !rb.empty()) {
        lo = std::min(ra[0].psnr, rb[0].psnr);
        hi = std::min(best(ra), best(rb));
    }
    if (from) *from = lo;
    if (to) *to = hi;
    if (!(hi > lo)) return 0;
    // The midpoints of 256 equal steps: a steady sum for curves of a few
    // points each, whose pieces are short against the range.
    const int steps = 256;
    for (int k = 0; k < steps; ++k) {
        const double q = lo + (hi - lo) * (k + 0.5) / steps;
        sum += std::log2(bytes_on_rising(rb, q) / bytes_on_rising(ra, q));
    }
    return sum / steps;
}

}  // namespace srm
