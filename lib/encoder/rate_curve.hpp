// rate_curve.hpp - how two codings of one mesh compare over all their
// rates: bytes a client needs for each distance to the input.
#ifndef SRMESH_RATE_CURVE_HPP
#define SRMESH_RATE_CURVE_HPP

#include <cstddef>
#include <vector>

namespace srm {

// One measured prefix: its bytes and its RMS surface PSNR to the input.
struct RatePoint {
    double bytes = 0, psnr = 0;
};

// How many bytes a file's prefixes need to reach `psnr`, from its measured
// prefixes (the first of them its head): the head's bytes at or below the
// head's PSNR; between two prefixes, log-bytes linear in PSNR; 0 above the
// best the file reaches. The PSNR is taken as the best of the prefixes up
// to each one, so that the curve only rises, and at most 200 dB (an exact
// copy's infinite PSNR counts as that).
double bytes_for(const std::vector<RatePoint> &curve, double psnr);

// The mean, over PSNRs from the lower of the two heads' to the lower of
// the two files' best, of log2(bytes b needs / bytes a needs): below zero,
// b gives the same distance to the input for fewer bytes (Bjontegaard's
// delta rate, with a head that costs its bytes at every quality below it).
// `from` and `to` get the range; returns 0 where it is empty.
double mean_log2_bytes_ratio(const std::vector<RatePoint> &a, const std::vector<RatePoint> &b, double *from = nullptr,
                             double *to = nullptr);

}  // namespace srm

#endif
