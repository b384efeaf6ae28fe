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
    if (file_.size() < info_.head_size)
        throw srm::Error(path + ": " + std::to_string(file_.size()) + " bytes, fewer than the head (header, base mesh, "
                         "index part 0) of " + std::to_string(info_.head_size) + ": nothing to rebuild yet");
    if (file_.size() > info_.file_size) throw srm::Error(path + ": bytes after the end of the container");
    ws_.resize(srm_decoder_workspace_size(&info_, level));
    if (ws_.empty()) throw srm::Error("the mesh at that level is too large for this machine");
    check(srm_decoder_init(&dec_, ws_.data(), ws_.size(), file_.data(), file_.size(), level), path.c_str());
    info_ = *srm_decoder_info(dec_);
}

// Fetches a range from the "server": the file, which may be a prefix.
static void need(const std::vector<uint8_t> &file, uint64_t offset, uint64_t size) {
    if (offset + size > file.size())
        throw srm::Error("the choice needs bytes " + std::to_string(offset) + ".." + std::to_string(offset + size) +
                         ", past the end of this prefix of the file (" + std::to_string(file.size()) + " bytes)");
}

Session::Choice Session::choose(uint64_t budget, const srm_view &view) {
    Choice c;
    std::vector<uint8_t> ws(srm_plan_workspace_size(&info_));
    c.target.resize(info_.num_segments);
    // The library says when the next index part is worth its bytes; a prefix
    // of the file may not hold it, and then the choice is among what it has.
    for (;;) {
        srm_plan p;
        check(srm_decoder_plan(dec_, &view, budget, ws.data(), ws.size(), c.target.data(), &p), "plan");
        if (p.part_size && p.part_offset + p.part_size <= file_.size()) {
            check(srm_decoder_feed(dec_, p.part_offset, file_.data() + p.part_offset, size_t(p.part_size)), "index part");
            c.parts.push_back({p.part_offset, p.part_size});
            c.bytes += p.part_size;
            budget -= p.part_size;
            continue;
        }
        if (p.part_size) {  // plan again without parts: the budget to known chunks only
            srm_tables t;
            check(srm_decoder_tables(dec_, &t), "tables");
            std::vector<float> w(info_.num_segments);
            check(srm_weights(&t, &view, w.data()), "weights");
            std::vector<uint8_t> sws(srm_select_workspace_size(t.num_segments, t.num_chunks));
            check(srm_select(&t, w.data(), nullptr, budget, sws.data(), sws.size(), c.target.data(), &p.bytes), "select");
        }
        if (!p.part_size && p.tail_size && p.tail_offset + p.tail_size <= file_.size())
            c.tail = srm_range{p.tail_offset, p.tail_size};
        srm_tables t;
        check(srm_decoder_tables(dec_, &t), "tables");
        uint32_t n = 0;
        srm_select_ranges(&t, nullptr, c.target.data(), nullptr, 0, &n);
        c.ranges.resize(n);
        check(srm_select_ranges(&t, nullptr, c.target.data(), c.ranges.data(), n, &n), "ranges");
        c.bytes += p.bytes;
        return c;
    }
}

void Session::feed(const std::vector<srm_range> &ranges) {
    for (const srm_range &r : ranges) {
        need(file_, r.offset, r.size);
        check(srm_decoder_feed(dec_, r.offset, file_.data() + r.offset, size_t(r.size)), "feed");
    }
}

uint32_t Session::parts_held() const {
    srm_status st;
    srm_decoder_status(dec_, &st);
    return st.parts_held;
}

void Session::feed_state(uint32_t parts, const std::vector<uint32_t> &held) {
    if (parts < 1 || parts > info_.layers)
        throw srm::Error("the state holds " + std::to_string(parts) + " index parts; the container has " +
                         std::to_string(info_.layers));
    while (parts_held() < parts) {
        srm_status st;
        check(srm_decoder_status(dec_, &st), "status");
        need(file_, st.next_part_offset, st.next_part_size);
        check(srm_decoder_feed(dec_, st.next_part_offset, file_.data() + st.next_part_offset, st.next_part_size),
              "index part");
    }
    for (uint32_t s = 0; s < info_.num_segments; ++s) {
        srm_segment_info g;
        check(srm_decoder_segment(dec_, s, &g), "segment");
        if (held[s] > g.num_chunks)
            throw srm::Error("the state holds " + std::to_string(held[s]) + " chunks of segment " + std::to_string(s) +
                             ", whose index parts held describe " + std::to_string(g.num_chunks));
        for (uint32_t j = g.held; j < held[s]; ++j) {
            uint32_t size;
            uint64_t off;
            check(srm_decoder_chunk(dec_, s, j, &size, &off, nullptr), "chunk");
            if (!size) continue;
            need(file_, off, size);
            check(srm_decoder_feed(dec_, off, file_.data() + off, size), "feed");
        }
    }
}

double Session::model_distortion(const std::vector<uint32_t> &target, const srm_view &view) {
    srm_tables t;
    check(srm_decoder_tables(dec_, &t), "tables");
    std::vector<float> w(info_.num_segments);
    check(srm_weights(&t, &view, w.data()), "weights");
    double d = 0;
    for (uint32_t s = 0; s < info_.num_segments; ++s) {
        const uint32_t r = target[s];
        d += double(w[s]) * (r ? t.chunk_g[t.seg_first[s] + r - 1] : t.seg_g0[s]);
    }
    return d;
}

std::vector<uint32_t> Session::held() const {
    std::vector<uint32_t> h(info_.num_segments);
    for (uint32_t s = 0; s < info_.num_segments; ++s) {
        srm_segment_info g;
        srm_decoder_segment(dec_, s, &g);
        h[s] = g.held;
    }
    return h;
}

uint64_t Session::held_bytes() const {
    srm_status st;
    srm_decoder_status(dec_, &st);
    return st.bytes_held;
}

uint64_t Session::fetch(uint64_t budget) {
    srm_view v{};
    v.mode = SRM_MODE_UNIFORM;
    const Choice c = choose(budget, v);
    feed(c.ranges);
    return c.bytes;
}

uint64_t Session::fetch_prefix(uint64_t bytes) {
    bytes = std::min<uint64_t>(bytes, file_.size());
    uint64_t taken = 0;
    check(srm_decoder_feed_stream(dec_, 0, file_.data(), size_t(bytes), &taken), "feed");
    return taken;
}

uint64_t Session::fetch_all() { return fetch_prefix(file_.size()); }

uint64_t Session::spend(const std::string &budget, const srm_view &view) {
    const uint64_t used = held_bytes();
    if (budget.empty()) return fetch_all();
    char *end = nullptr;
    const unsigned long long b = std::strtoull(budget.c_str(), &end, 10);
    if (*end || budget[0] == '-') throw UsageError("--budget takes a byte count");
    if (b < used)
        throw srm::Error("the budget is below the head (header, base mesh, index part 0) and what is held: " +
                         std::to_string(used) + " bytes");
    const Choice c = choose(b - used, view);
    feed(c.ranges);
    return used + c.bytes;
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
