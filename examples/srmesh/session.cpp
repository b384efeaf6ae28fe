// session.cpp - see session.hpp.
#include "session.hpp"

#include "cli.hpp"

#include <algorithm>
#include <cmath>

namespace cli {

static void check(srm_error e, const char *what) {
    if (e != SRM_OK) throw srm::Error(std::string(what) + ": " + srm_error_string(e));
}

Session::Session(const std::string &path, uint32_t level) : file_(srm::read_file(path)) {
    check(srm_read_header(file_.data(), file_.size(), &info_), path.c_str());
    if (level == 0xFFFFFFFFu) level = info_.levels;
    if (level > info_.levels)
        throw srm::Error("the container has " + std::to_string(info_.levels) + " levels; --level " +
                         std::to_string(level) + " is beyond them");
    if (file_.size() < info_.file_size) throw srm::Error(path + ": the file is shorter than its header says");
    if (file_.size() > info_.file_size) throw srm::Error(path + ": bytes after the end of the container");
    ws_.resize(srm_decoder_workspace_size(&info_, level));
    if (ws_.empty()) throw srm::Error("the mesh at that level is too large for this machine");
    check(srm_decoder_init(&dec_, ws_.data(), ws_.size(), file_.data(), file_.size(), level), path.c_str());
}

Session::Choice Session::choose(uint64_t budget, const srm_view &view) {
    srm_tables t;
    check(srm_decoder_tables(dec_, &t), "tables");
    std::vector<float> w(info_.num_trees);
    check(srm_weights(&t, &view, w.data()), "weights");
    std::vector<uint8_t> ws(srm_select_workspace_size(info_.num_trees, info_.num_chunks));
    Choice c;
    c.target.resize(info_.num_trees);
    check(srm_select(&t, w.data(), nullptr, budget, ws.data(), ws.size(), c.target.data(), &c.bytes), "select");
    uint32_t n = 0;
    srm_select_ranges(&t, nullptr, c.target.data(), nullptr, 0, &n);
    c.ranges.resize(n);
    check(srm_select_ranges(&t, nullptr, c.target.data(), c.ranges.data(), n, &n), "ranges");
    c.ranges.resize(n);
    return c;
}

void Session::feed(const std::vector<srm_range> &ranges) {
    for (const srm_range &r : ranges) check(srm_decoder_feed(dec_, r.offset, file_.data() + r.offset, r.size), "feed");
}

void Session::feed_state(const std::vector<uint32_t> &held) {
    for (uint32_t k = 0; k < info_.num_trees; ++k) {
        srm_tree_info t;
        check(srm_decoder_tree(dec_, k, &t), "tree");
        if (held[k] > t.num_chunks)
            throw srm::Error("the state holds " + std::to_string(held[k]) + " chunks of tree " + std::to_string(k) +
                             ", which has " + std::to_string(t.num_chunks));
        uint64_t bytes = 0;
        for (uint32_t j = 0; j < held[k]; ++j) {
            uint32_t size;
            check(srm_decoder_chunk(dec_, k, j, &size, nullptr, nullptr), "chunk");
            bytes += size;
        }
        if (bytes) check(srm_decoder_feed(dec_, t.offset, file_.data() + t.offset, bytes), "feed");
    }
}

double Session::model_distortion(const std::vector<uint32_t> &target, const srm_view &view) {
    srm_tables t;
    check(srm_decoder_tables(dec_, &t), "tables");
    std::vector<float> w(info_.num_trees);
    check(srm_weights(&t, &view, w.data()), "weights");
    double d = 0;
    for (uint32_t k = 0; k < info_.num_trees; ++k) {
        const uint32_t r = target[k];
        d += double(w[k]) * (r ? t.chunk_g[t.tree_first[k] + r - 1] : t.tree_g0[k]);
    }
    return d;
}

std::vector<uint32_t> Session::held() const {
    std::vector<uint32_t> h(info_.num_trees);
    for (uint32_t k = 0; k < info_.num_trees; ++k) {
        srm_tree_info t;
        srm_decoder_tree(dec_, k, &t);
        h[k] = t.held;
    }
    return h;
}

uint64_t Session::held_bytes() const {
    uint64_t b = 0;
    for (uint32_t k = 0; k < info_.num_trees; ++k) {
        srm_tree_info t;
        srm_decoder_tree(dec_, k, &t);
        for (uint32_t j = 0; j < t.held; ++j) {
            uint32_t size;
            srm_decoder_chunk(dec_, k, j, &size, nullptr, nullptr);
            b += size;
        }
    }
    return b;
}

uint64_t Session::fetch(uint64_t budget) {
    srm_view v{};
    v.mode = SRM_MODE_UNIFORM;
    const Choice c = choose(budget, v);
    feed(c.ranges);
    return c.bytes;
}

uint64_t Session::spend(const std::string &budget, const srm_view &view) {
    uint64_t used = info_.head_size + held_bytes();
    if (budget.empty()) {
        fetch_all();
        return info_.file_size;
    }
    char *end = nullptr;
    const unsigned long long b = std::strtoull(budget.c_str(), &end, 10);
    if (*end || budget[0] == '-') throw UsageError("--budget takes a byte count");
    if (b < used)
        throw srm::Error("the budget is below the head (header, base mesh, index) and the chunks held: " +
                         std::to_string(used) + " bytes");
    const Choice c = choose(b - used, view);
    feed(c.ranges);
    return used + c.bytes;
}

void Session::fetch_all() {
    check(srm_decoder_feed(dec_, info_.head_size, file_.data() + info_.head_size, info_.streams_size), "feed");
}

srm_mesh Session::reconstruct() {
    srm_mesh m;
    check(srm_decoder_reconstruct(dec_, &m), "reconstruct");
    return m;
}

srm::Mesh Session::to_mesh(const srm_mesh &m) {
    srm::Mesh out;
    out.positions.assign(m.positions, m.positions + 3 * size_t(m.num_vertices));
    out.indices.assign(m.indices, m.indices + 3 * size_t(m.num_faces));
    return out;
}

double vertex_psnr(const srm_mesh &ref, const srm_mesh &m, double *rms) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, sum = 0;
    for (uint32_t i = 0; i < ref.num_vertices; ++i)
        for (int c = 0; c < 3; ++c) {
            const double a = ref.positions[3 * i + c], b = m.positions[3 * i + c];
            lo[c] = std::min(lo[c], a);
            hi[c] = std::max(hi[c], a);
            sum += (a - b) * (a - b);
        }
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const double r = std::sqrt(sum / std::max<uint32_t>(ref.num_vertices, 1));
    if (rms) *rms = r;
    return r > 0 ? 20 * std::log10(diag / r) : INFINITY;
}

}  // namespace cli
