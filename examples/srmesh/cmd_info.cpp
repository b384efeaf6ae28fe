// cmd_info.cpp - "srmesh info": what a container holds.
#include <algorithm>
#include <cstdio>

#include "cli.hpp"
#include "session.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh info FILE.srm [--trees] [--input MESH]\n"
    "\n"
    "Prints the header, the base mesh, the share of head and streams in the\n"
    "file, per-level sizes, wavelet energy and chunk statistics. --trees lists\n"
    "every tree. --input compares the full-rate mesh with the mesh it was made\n"
    "from: surface distance, faces facing against it, degenerate faces and\n"
    "topology.\n";

int cmd_info(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    const bool trees = args.has("--trees");
    const std::string input = args.value("--input", "");
    std::vector<std::string> pos = args.positional();
    if (pos.size() != 1) throw UsageError("give one container file");
    Session s(pos[0], 0xFFFFFFFFu);
    const srm_info &i = s.info();
    const double f = double(i.file_size);
    std::printf("container  version %u, base-mesh profile %u, %s wavelets, direction bits <= %u\n", i.version,
                i.profile, (i.flags & SRM_FLAG_SCALED) ? "scaled (Eq. 6)" : "unscaled", i.dir_bits);
    std::printf("grid       %u bits, origin (%g, %g, %g), range %g\n", i.grid.bits, i.grid.origin[0],
                i.grid.origin[1], i.grid.origin[2], i.grid.range);
    std::printf("base mesh  %u vertices, %u faces, %u edges (= trees)\n", i.num_base_vertices, i.num_base_faces,
                i.num_trees);
    for (uint32_t l = 0; l <= i.levels; ++l)
        std::printf("level %u    %llu vertices, %llu faces\n", l, (unsigned long long)srm_level_vertices(&i, l),
                    (unsigned long long)srm_level_faces(&i, l));
    std::printf("file       %llu bytes: header %u, base %u (%.1f%%), index %u (%.1f%%), streams %u (%.1f%%)\n",
                (unsigned long long)i.file_size, SRM_HEADER_SIZE, i.base_size, 100 * i.base_size / f, i.index_size,
                100 * i.index_size / f, i.streams_size, 100 * i.streams_size / f);
    std::vector<uint32_t> sizes;
    uint32_t empty = 0, most = 0;
    double g0 = 0;
    for (uint32_t k = 0; k < i.num_trees; ++k) {
        srm_tree_info t;
        srm_decoder_tree(s.decoder(), k, &t);
        g0 += t.g0;
        empty += t.num_chunks == 0;
        most = std::max(most, t.num_chunks);
        for (uint32_t j = 0; j < t.num_chunks; ++j) {
            uint32_t sz;
            srm_decoder_chunk(s.decoder(), k, j, &sz, nullptr, nullptr);
            sizes.push_back(sz);
        }
        if (trees)
            std::printf("tree %-6u chunks %-3u bytes %-7u N (%+.3f %+.3f %+.3f) C %.3f G0 %.4g\n", k, t.num_chunks,
                        t.size, t.normal[0], t.normal[1], t.normal[2], t.c, t.g0);
    }
    std::sort(sizes.begin(), sizes.end());
    std::printf("chunks     %u: %u trees without any, at most %u in a tree\n", i.num_chunks, empty, most);
    if (!sizes.empty())
        std::printf("chunk size min %u, median %u, max %u bytes\n", sizes.front(), sizes[sizes.size() / 2],
                    sizes.back());
    std::printf("distortion G0 summed over trees %.6g (grid units^2, weighted by W_l)\n", g0);
    s.fetch_all();
    const srm_mesh full = s.reconstruct();
    for (uint32_t l = 1; l <= full.level; ++l)
        std::printf("level %u    wavelet energy %.6g (grid units^2, full rate)\n", l, full.wavelet_energy[l - 1]);
    if (!input.empty()) {
        const srm::SurfaceComparison c = srm::compare_surfaces(Session::to_mesh(full), srm::load_mesh(input));
        std::printf("fit        RMS %.4g (%.1f dB), Hausdorff %.4g (%.1f dB) over diagonal %.4g\n", c.rms, c.psnr_rms,
                    c.hausdorff, c.psnr_hausdorff, c.diagonal);
        std::printf("faces      %zu facing against the input's nearest face, %zu degenerate\n", c.flipped,
                    c.degenerate);
        std::printf("topology   genus %ld, %zu boundary loops, %zu components; input %ld, %zu, %zu%s\n", c.genus,
                    c.boundary_loops, c.components, c.reference_genus, c.reference_boundary_loops,
                    c.reference_components,
                    c.genus == c.reference_genus && c.boundary_loops == c.reference_boundary_loops &&
                            c.components == c.reference_components
                        ? " (same)"
                        : " (DIFFERENT)");
    }
    return 0;
}

}  // namespace cli
