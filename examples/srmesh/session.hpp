// session.hpp - a decoder over a container file held in memory, as the
// commands use it: a client that fetches from the file what a real one
// would fetch from a server, by the same rules.
#ifndef SRMESH_SESSION_HPP
#define SRMESH_SESSION_HPP

#include <string>
#include <vector>

#include "srmesh.h"
#include "srmesh_encoder.hpp"

namespace cli {

class Session {
public:
    // level: 0xFFFFFFFF = finest. The file may be a prefix of a container
    // (what a download has so far) as long as it holds the head.
    Session(const std::string &path, uint32_t level);
    const srm_info &info() const { return info_; }
    srm_decoder *decoder() { return dec_; }
    const std::vector<uint8_t> &file() const { return file_; }
    bool is_prefix() const { return file_.size() < info_.file_size; }
    // What `budget` more bytes buy under `view`: the index parts fetched on
    // the way (fed as they come, as a client must before it can choose
    // among their chunks) and the chunks chosen (not fed yet).
    struct Choice {
        std::vector<srm_range> parts;
        std::vector<uint32_t> target;  // chunks per segment after it
        std::vector<srm_range> ranges;
        uint64_t bytes = 0;            // parts and chunks
        srm_range tail{0, 0};          // the start of one more chunk (srm_plan's tail), not fed
    };
    Choice choose(uint64_t budget, const srm_view &view);
    void feed(const std::vector<srm_range> &ranges);
    // Feeds index parts up to `parts` and each segment's first held[s]
    // chunks (a state from elsewhere).
    void feed_state(uint32_t parts, const std::vector<uint32_t> &held);
    std::vector<uint32_t> held() const;
    uint32_t parts_held() const;
    // sum_s F_s G_s(target[s]) with the weights of `view` (its mode).
    double model_distortion(const std::vector<uint32_t> &target, const srm_view &view);
    uint64_t held_bytes() const;  // head, parts and chunks
    // choose() + feed() with uniform weights; returns the bytes fed.
    uint64_t fetch(uint64_t budget);
    // Everything the file holds, front to back; returns the bytes taken.
    uint64_t fetch_all();
    // The first `bytes` bytes of the file, as a front-to-back read has
    // them; returns the bytes of the whole units among them.
    uint64_t fetch_prefix(uint64_t bytes);
    // Feeds what a total of `budget` bytes (a decimal count; head and what
    // is held included; empty: everything) buys under `view`, and returns
    // the bytes used so. Errors if it does not cover the head.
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
