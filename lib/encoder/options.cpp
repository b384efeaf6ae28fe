// options.cpp - error code names and the ranges of the encoder's options.
#include <cmath>

#include "mesh_internal.hpp"
#include "srmesh.h"

namespace srm {

const char *error_code_name(ErrorCode code) {
    switch (code) {
    case ErrorCode::other: return "other";
    case ErrorCode::cannot_open: return "cannot_open";
    case ErrorCode::cannot_write: return "cannot_write";
    case ErrorCode::unsupported_format: return "unsupported_format";
    case ErrorCode::malformed_file: return "malformed_file";
    case ErrorCode::empty_mesh: return "empty_mesh";
    case ErrorCode::bad_option: return "bad_option";
    }
    return "unknown";
}

namespace {

void in_range(const char *what, long v, long lo, long hi, bool zero_ok) {
    if ((zero_ok && v == 0) || (v >= lo && v <= hi)) return;
    throw Error(std::string(what) + " must be " + (zero_ok ? "0 (automatic) or " : "") + std::to_string(lo) + ".." +
                    std::to_string(hi) + " (got " + std::to_string(v) + ")",
                ErrorCode::bad_option);
}

}  // namespace

void check_options(const EncodeOptions &o) {
    in_range("base faces", o.base_faces, 4, 10000000, true);
    in_range("levels", o.levels, 1, SRM_MAX_LEVELS, true);
    in_range("grid bits", o.grid_bits, 8, 20, false);
    in_range("base bits", o.base_bits, 8, 20, true);
    if (o.base_bits > 0 && (o.base_bits > o.grid_bits || o.base_bits + SRM_MAX_BASE_SHIFT < o.grid_bits))
        throw Error("base bits must be the grid's (" + std::to_string(o.grid_bits) + ") or at most " +
                        std::to_string(SRM_MAX_BASE_SHIFT) + " fewer (got " + std::to_string(o.base_bits) + ")",
                    ErrorCode::bad_option);
    in_range("direction bits", o.dir_bits, 1, 12, false);
    in_range("tangent shift", o.tangent_shift, 0, SRM_MAX_TANGENT_SHIFT, false);
    in_range("trees per segment", o.segment_trees, 1, 255, true);
    in_range("repair passes", o.repair_passes, 0, 100000, false);
    in_range("relax passes", o.relax_passes, 0, 100000, false);
    in_range("reach passes", o.reach_passes, 0, 100000, false);
    in_range("threads", o.threads, 1, 1024, true);
    using W = EncodeOptions::Wavelets;
    if (o.wavelets != W::best && o.wavelets != W::frame && o.wavelets != W::vector)
        throw Error("wavelets must be best, frame or vector", ErrorCode::bad_option);
    if (o.layer_ratio != 0 && !(o.layer_ratio > 1 && o.layer_ratio <= 1000))
        throw Error("the layer ratio must be 0 (automatic) or above 1, at most 1000 (got " +
                        std::to_string(o.layer_ratio) + ")",
                    ErrorCode::bad_option);
    if (!(o.ceiling_db >= 0 && o.ceiling_db <= 400))
        throw Error("the ceiling must be 0..400 dB (got " + std::to_string(o.ceiling_db) + ")", ErrorCode::bad_option);
    if (!(o.fit_target_db >= 0 && o.fit_target_db <= 400))
        throw Error("the fit target must be 0..400 dB (got " + std::to_string(o.fit_target_db) + ")",
                    ErrorCode::bad_option);
}

}  // namespace srm
