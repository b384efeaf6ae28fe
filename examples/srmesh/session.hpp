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
    // Chooses chunks for `budget` more bytes (weights NULL: all 1) and feeds
    // them; returns the bytes fed.
    uint64_t fetch(uint64_t budget, const float *weights);
    void fetch_all();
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
