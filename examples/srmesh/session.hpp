// session.hpp - a decoder over a container file held in memory, as the
// commands use it (a real client would fetch the ranges it selects).
#ifndef SRMESH_SESSION_HPP
#define SRMESH_SESSION_HPP

#include <string>
#include <vector>

#include "srmesh.h"
#include "srmesh_encoder.hpp"

namespace cli {

class Session {
public:
    Session(const std::string &path, uint32_t level);  // level: 0xFFFFFFFF = finest
    const srm_info &info() const { return info_; }
    srm_decoder *decoder() { return dec_; }
    const std::vector<uint8_t> &file() const { return file_; }
    // What a choice of chunks for `budget` more bytes under `view` asks for.
    struct Choice {
        std::vector<uint32_t> target;  // chunks per tree after it
        std::vector<srm_range> ranges;
        uint64_t bytes = 0;
    };
    Choice choose(uint64_t budget, const srm_view &view);
    void feed(const std::vector<srm_range> &ranges);
    // Feeds each tree's first held[k] chunks (a state from elsewhere).
    void feed_state(const std::vector<uint32_t> &held);
    std::vector<uint32_t> held() const;
    // sum_k F_k G_k(target[k]) with the weights of `view` (its mode).
    double model_distortion(const std::vector<uint32_t> &target, const srm_view &view);
    uint64_t held_bytes() const;
    // choose() + feed() with uniform weights; returns the bytes fed.
    uint64_t fetch(uint64_t budget);
    void fetch_all();
    // Feeds what a total of `budget` bytes (a decimal count; head and the
    // chunks held included; empty: everything) buys under `view`, and
    // returns the bytes used so. Errors if it does not cover the head.
    uint64_t spend(const std::string &budget, const srm_view &view);
    srm_mesh reconstruct();
    static srm::Mesh to_mesh(const srm_mesh &m);

private:
    std::vector<uint8_t> file_, ws_;
    srm_info info_{};
    srm_decoder *dec_ = nullptr;
};

// Root-mean-square vertex distance between two meshes with the same vertices,
// as PSNR over the bounding-box diagonal of `ref`.
double vertex_psnr(const srm_mesh &ref, const srm_mesh &m, double *rms);

}  // namespace cli

#endif
