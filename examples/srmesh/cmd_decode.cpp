// cmd_decode.cpp - "srmesh decode": a container (or a prefix of it) to a mesh.
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "cli.hpp"
#include "session.hpp"
#include "view_args.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh decode FILE.srm [-o OUT.obj|.ply|.glb] [options]\n"
    "\n"
    "Rebuilds the mesh from a container, from all of it, from what a byte\n"
    "budget buys, or from a prefix of the file (what a download has so far),\n"
    "and reports the size and the quality against the full-rate mesh (PSNR of\n"
    "vertex positions over the bounding-box diagonal).\n"
    "\n"
    "options:\n"
    "  -o FILE          write the mesh (OBJ, PLY or GLB by extension)\n"
    "  --level L        rebuild at level L (default: the finest)\n"
    "  --budget BYTES   total bytes to use, head (header, base mesh, index part 0)\n"
    "                   and what is held included; index parts and chunks are\n"
    "                   chosen for the view below (view-independently without one).\n"
    "                   Default: everything the file holds\n"
    "  --sweep P,P,...  at these percentages of the file, one line each: the\n"
    "                   file's first bytes as a front-to-back read has them, and\n"
    "                   the same number of bytes chosen view-independently\n";

static int sweep(const std::string &path, uint32_t level, const std::string &list) {
    Session full(path, level);
    if (full.is_prefix()) throw srm::Error(path + " is a prefix of a container; --sweep needs all of it");
    full.fetch_all();
    const srm_mesh ref = full.reconstruct();
    const srm_info &info = full.info();
    std::printf("%8s %10s %9s %12s %12s\n", "percent", "bytes", "bits/vtx", "prefix dB", "chosen dB");
    size_t at = 0;
    while (at < list.size()) {
        const size_t comma = std::min(list.find(',', at), list.size());
        const std::string item = list.substr(at, comma - at);
        at = comma + 1;
        char *end = nullptr;
        const double pct = std::strtod(item.c_str(), &end);
        if (*end || !(pct > 0 && pct <= 100)) throw UsageError("--sweep takes percentages in (0, 100]");
        const uint64_t budget = uint64_t(pct / 100.0 * double(info.file_size));
        if (budget < info.head_size) {
            std::printf("%7.1f%% %10llu  (below the head of %llu bytes)\n", pct, (unsigned long long)budget,
                        (unsigned long long)info.head_size);
            continue;
        }
        Session prefix(path, level), chosen(path, level);
        prefix.fetch_prefix(budget);
        chosen.fetch(budget - info.head_size);
        const double p1 = vertex_psnr(ref, prefix.reconstruct(), nullptr);
        const double p2 = vertex_psnr(ref, chosen.reconstruct(), nullptr);
        std::printf("%7.1f%% %10llu %9.3f %12.2f %12.2f\n", pct, (unsigned long long)budget,
                    8.0 * double(budget) / double(ref.num_vertices), p1, p2);
    }
    std::printf("(bits per vertex of the semi-regular mesh; PSNR of vertex positions\n"
                " against the full-rate mesh, over its bounding-box diagonal)\n");
    return 0;
}

int cmd_decode(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        std::fputs(kViewHelp, stdout);
        return 0;
    }
    const std::string out = args.value("-o", "");
    const long level = args.integer("--level", -1, 0, 8);
    const std::string budget_s = args.value("--budget", "");
    const std::string sweep_s = args.value("--sweep", "");
    const std::string have = args.value("--have", "");
    const srm_view view = parse_view(args);
    std::vector<std::string> pos = args.positional();
    if (pos.size() != 1) throw UsageError("give one container file");
    if (!out.empty()) check_output(out, "obj ply glb");
    if (!sweep_s.empty()) return sweep(pos[0], level < 0 ? 0xFFFFFFFFu : uint32_t(level), sweep_s);
    Session s(pos[0], level < 0 ? 0xFFFFFFFFu : uint32_t(level));
    const srm_info &info = s.info();
    if (!have.empty()) {
        const State st = read_state(have, info.num_segments);
        s.feed_state(st.parts, st.held);
    }
    if (budget_s.empty() && view.mode != SRM_MODE_UNIFORM)
        throw UsageError("a view needs --budget (everything would be sent)");
    const uint64_t used = s.spend(budget_s, view);
    const srm_mesh m = s.reconstruct();
    const srm::Mesh mesh = Session::to_mesh(m);
    srm_status st;
    srm_decoder_status(s.decoder(), &st);
    std::printf("decoded    level %u: %u vertices, %u faces\n", m.level, m.num_vertices, m.num_faces);
    if (s.is_prefix())
        std::printf("file       a prefix: %zu of %llu bytes (%.1f%%)\n", s.file().size(),
                    (unsigned long long)info.file_size, 100.0 * double(s.file().size()) / double(info.file_size));
    std::printf("bytes      %llu of %llu (%.1f%%): head %llu, index parts %u of %u, %u chunks\n",
                (unsigned long long)used, (unsigned long long)info.file_size,
                100.0 * double(used) / double(info.file_size), (unsigned long long)info.head_size, st.parts_held,
                info.layers, st.chunks_held);
    if (used < info.file_size && !s.is_prefix()) {
        Session full(pos[0], m.level);
        full.fetch_all();
        const srm_mesh ref = full.reconstruct();
        double rms = 0;
        const double psnr = vertex_psnr(ref, m, &rms);
        std::printf("quality    %.2f dB PSNR against the full-rate mesh (RMS %.4g)\n", psnr, rms);
    }
    if (!out.empty()) {
        srm::save_mesh(out, mesh);
        std::printf("written    %s\n", out.c_str());
    }
    return 0;
}

}  // namespace cli
