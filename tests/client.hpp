// client.hpp - a decoder over a container held in memory, for the tests,
// benchmarks and the evaluation: it fetches from the file what a client
// would fetch from a server, by the library's own plan (srm_decoder_plan).
#ifndef SRMESH_TESTS_CLIENT_HPP
#define SRMESH_TESTS_CLIENT_HPP

#include <string>
#include <vector>

#include "srmesh.h"
#include "srmesh_encoder.hpp"

namespace srm_test {

inline void check(srm_error e, const char *what) {
    if (e != SRM_OK) throw srm::Error(std::string(what) + ": " + srm_error_string(e));
}

struct Client {
    const std::vector<uint8_t> *file;
    srm_info info{};
    std::vector<uint8_t> ws;
    srm_decoder *d = nullptr;
    std::vector<srm_range> last_ranges;  // the chunk ranges of the last spend()
    size_t last_parts = 0;               // and the index parts it fetched
    uint64_t last_tail = 0;              // and the bytes of the start of a chunk after them

    static constexpr uint32_t kFinest = 0xFFFFFFFFu;
    Client(const std::vector<uint8_t> &f, uint32_t level) : file(&f) {
        check(srm_read_header(f.data(), f.size(), &info), "header");
        if (level == kFinest) level = info.levels;
        ws.resize(srm_decoder_workspace_size(&info, level));
        if (ws.empty()) throw srm::Error("workspace size");
        check(srm_decoder_init(&d, ws.data(), ws.size(), f.data(), f.size(), level), "decoder init");
        info = *srm_decoder_info(d);
    }
    srm_tables tables() const {
        srm_tables t;
        check(srm_decoder_tables(d, &t), "tables");
        return t;
    }
    srm_status status() const {
        srm_status s;
        check(srm_decoder_status(d, &s), "status");
        return s;
    }
    void feed(uint64_t offset, uint64_t size) {
        check(srm_decoder_feed(d, offset, file->data() + offset, size_t(size)), "feed");
    }
    // What `budget` more bytes buy under `view` (NULL: view-independent):
    // index parts as the plan asks for them, then the chunks it chooses;
    // with `tail`, also the start of the chunk the plan names for the bytes
    // left (a one-off budget spent to the byte; a client that goes on
    // refining would fetch those bytes again with their chunk). Returns the
    // bytes fetched.
    uint64_t spend(uint64_t budget, const srm_view *view, std::vector<uint32_t> *target_out = nullptr, bool tail = false) {
        std::vector<uint8_t> pws(srm_plan_workspace_size(&info));
        std::vector<uint32_t> target(info.num_segments);
        uint64_t used = 0;
        last_parts = 0;
        last_tail = 0;
        for (;;) {
            srm_plan p;
            check(srm_decoder_plan(d, view, budget - used, pws.data(), pws.size(), target.data(), &p), "plan");
            if (p.part_size) {
                feed(p.part_offset, p.part_size);
                used += p.part_size;
                ++last_parts;
                continue;
            }
            const srm_tables t = tables();
            uint32_t n = 0;
            srm_select_ranges(&t, nullptr, target.data(), nullptr, 0, &n);
            last_ranges.assign(n, srm_range{});
            check(srm_select_ranges(&t, nullptr, target.data(), last_ranges.data(), n, &n), "ranges");
            for (const srm_range &r : last_ranges) feed(r.offset, r.size);
            used += p.bytes;
            if (tail && p.tail_size) {  // the budget's last bytes: the start of one more chunk
                uint64_t taken = 0;
                check(srm_decoder_feed_stream(d, p.tail_offset, file->data() + p.tail_offset, size_t(p.tail_size), &taken),
                      "tail");
                used += p.tail_size;
                last_tail = p.tail_size;
            }
            break;
        }
        if (target_out) *target_out = target;
        return used;
    }
    // Every index part, no chunk.
    void feed_parts() {
        for (;;) {
            const srm_status st = status();
            if (st.next_part_size == 0) return;
            feed(st.next_part_offset, st.next_part_size);
        }
    }
    // The file's first `bytes` bytes as a front-to-back read has them.
    uint64_t feed_prefix(uint64_t bytes) {
        uint64_t taken = 0;
        if (bytes > file->size()) bytes = file->size();
        check(srm_decoder_feed_stream(d, 0, file->data(), size_t(bytes), &taken), "feed");
        return taken;
    }
    void feed_all() { feed_prefix(file->size()); }
    srm_mesh reconstruct() {
        srm_mesh m;
        check(srm_decoder_reconstruct(d, &m), "reconstruct");
        return m;
    }
    // sum_s G_s(r_s) over the chunks held, from the tables.
    double table_distortion() const {
        const srm_tables t = tables();
        double g = 0;
        for (uint32_t s = 0; s < t.num_segments; ++s) {
            const uint32_t r = t.seg_held ? t.seg_held[s] : 0;
            g += r ? t.chunk_g[t.seg_first[s] + r - 1] : t.seg_g0[s];
        }
        return g;
    }
};

}  // namespace srm_test

#endif
