// cmd_info.cpp - "srmesh info": what a container (or a prefix of it) holds.
#include <algorithm>
#include <cstdio>

#include "cli.hpp"
#include "session.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh info FILE.srm [--segments] [--input MESH [--worst N]]\n"
    "\n"
    "Prints the header, the head's parts (header, base mesh, index part 0), the\n"
    "layers and their index parts, per-level sizes, wavelet energy and chunk\n"
    "statistics. FILE may be a prefix of a container: then it says what the\n"
    "prefix holds and how much of the file that is. --segments lists every\n"
    "segment. --input compares the full-rate mesh with the mesh it was made\n"
    "from: surface distance, faces facing against it, degenerate faces and\n"
    "topology. --worst N (with --input) says where the Hausdorff distance\n"
    "comes from: how many vertices, and how many face centres, of each mesh\n"
    "lie farther from the other's surface than 50, 55, 60 and 65 dB below the\n"
    "input's bounding-box diagonal, and the N farthest of each (exact closest\n"
    "points), with their positions; input vertices and faces are numbered\n"
    "after cleaning (unused vertices removed, duplicates welded), as the\n"
    "encoder saw them. The sampled Hausdorff distance above can be a little\n"
    "larger than both, where the farthest point lies elsewhere in a face.\n";

int cmd_info(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    const bool segments = args.has("--segments");
    const std::string input = args.value("--input", "");
    const long worst = args.integer("--worst", -1, 0, 1000000);
    if (worst >= 0 && input.empty()) throw UsageError("--worst needs --input");
    std::vector<std::string> pos = args.positional();
    if (pos.size() != 1) throw UsageError("give one container file");
    Session s(pos[0], 0xFFFFFFFFu);
    s.fetch_all();
    const srm_info &i = s.info();
    const double f = double(i.file_size);
    srm_status st;
    srm_decoder_status(s.decoder(), &st);
    if (i.flags & SRM_FLAG_FRAME)
        std::printf("container  version %u, base-mesh profile %u, %s wavelets in local frames, along the surface "
                    "%u bits coarser\n",
                    i.version, i.profile, (i.flags & SRM_FLAG_SCALED) ? "scaled (Eq. 6)" : "unscaled", i.tangent_shift);
    else
        std::printf("container  version %u, base-mesh profile %u, %s vector wavelets, direction bits <= %u\n",
                    i.version, i.profile, (i.flags & SRM_FLAG_SCALED) ? "scaled (Eq. 6)" : "unscaled", i.dir_bits);
    std::printf("grid       %u bits (the base mesh's %u), origin (%g, %g, %g), range %g\n", i.grid.bits,
                i.grid.bits - i.grid.shift, i.grid.origin[0], i.grid.origin[1], i.grid.origin[2], i.grid.range);
    std::printf("base mesh  %u vertices, %u faces, %u edges (= trees)%s\n", i.num_base_vertices, i.num_base_faces,
                i.num_trees, (i.flags & SRM_FLAG_CREASES) ? ", some of them creases" : "");
    std::printf("segments   %u of up to %u trees each, %u layers\n", i.num_segments, i.segment_trees, i.layers);
    for (uint32_t l = 0; l <= i.levels; ++l)
        std::printf("level %u    %llu vertices, %llu faces\n", l, (unsigned long long)srm_level_vertices(&i, l),
                    (unsigned long long)srm_level_faces(&i, l));
    std::printf("file       %llu bytes\n", (unsigned long long)i.file_size);
    std::printf("head       %llu bytes (%.1f%%): header %u, base mesh %u, index part 0 %u\n",
                (unsigned long long)i.head_size, 100 * double(i.head_size) / f, i.header_size, i.base_size,
                i.part0_size);
    if (s.is_prefix())
        std::printf("prefix     %zu of %llu bytes (%.1f%%): index parts %u of %u, %u chunks, %llu bytes usable\n",
                    s.file().size(), (unsigned long long)i.file_size, 100.0 * double(s.file().size()) / f,
                    st.parts_held, i.layers, st.chunks_held, (unsigned long long)st.prefix_held);
    // Parts and layers, as far as the index parts held go.
    srm_tables t;
    srm_decoder_tables(s.decoder(), &t);
    uint64_t index = i.part0_size, chunk_bytes = 0;
    std::vector<uint32_t> sizes;
    uint32_t empty = 0;
    double g0 = 0;
    for (uint32_t g = 0; g < i.num_segments; ++g) {
        srm_segment_info si;
        srm_decoder_segment(s.decoder(), g, &si);
        g0 += si.g0;
        empty += si.g0 == 0;
        for (uint32_t j = 0; j < si.num_chunks; ++j) {
            uint32_t sz;
            srm_decoder_chunk(s.decoder(), g, j, &sz, nullptr, nullptr);
            if (sz) sizes.push_back(sz);
            chunk_bytes += sz;
        }
        if (segments)
            std::printf("segment %-5u trees %u..%u chunks %-3u bytes %-7llu N (%+.3f %+.3f %+.3f) C %.3f G0 %.4g\n",
                        g, si.first_tree, si.first_tree + si.num_trees - 1, si.num_chunks,
                        (unsigned long long)si.bytes, si.normal[0], si.normal[1], si.normal[2], si.c, si.g0);
    }
    // The parts after the first: what is neither head nor chunk.
    index = st.parts_held == i.layers ? i.file_size - i.head_size - chunk_bytes + i.part0_size : 0;
    if (st.parts_held == i.layers)
        std::printf("index      %llu bytes in %u parts (%.2f%% of the file)\n", (unsigned long long)index, i.layers,
                    100 * double(index) / f);
    std::sort(sizes.begin(), sizes.end());
    std::printf("chunks     %zu non-empty, %llu bytes; %u segments without wavelets\n", sizes.size(),
                (unsigned long long)chunk_bytes, empty);
    if (!sizes.empty())
        std::printf("chunk size min %u, median %u, max %u bytes\n", sizes.front(), sizes[sizes.size() / 2],
                    sizes.back());
    std::printf("distortion G0 summed over segments %.6g (grid units^2, weighted by W_l)\n", g0);
    const srm_mesh full = s.reconstruct();
    for (uint32_t l = 1; l <= full.level; ++l)
        std::printf("level %u    wavelet energy %.6g (grid units^2, %s)\n", l, full.wavelet_energy[l - 1],
                    s.is_prefix() ? "from the prefix" : "full rate");
    if (!input.empty()) {
        if (s.is_prefix()) std::printf("(the comparison below is of what the prefix rebuilds)\n");
        const srm::Mesh rebuilt = Session::to_mesh(full), original = srm::load_mesh(input);
        const srm::SurfaceComparison c = srm::compare_surfaces(rebuilt, original);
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
        if (worst >= 0) {
            const std::vector<double> db = {50, 55, 60, 65};
            const srm::FarPoints fp = srm::far_points(rebuilt, original, size_t(worst), db);
            auto list = [&](const char *what, const char *kind, const char *one, const std::vector<srm::FarPoint> &pts,
                            const std::vector<size_t> &beyond, size_t n, const char *to) {
                std::printf("far        %s %s farther from the %s than 50 / 55 / 60 / 65 dB: %zu / %zu / %zu / %zu of "
                            "%zu\n",
                            what, kind, to, beyond[0], beyond[1], beyond[2], beyond[3], n);
                for (const srm::FarPoint &f : pts)
                    std::printf("             %6.1f dB  %s %s %zu at (%g, %g, %g), %.4g away\n", f.psnr, what, one, f.vertex,
                                f.position[0], f.position[1], f.position[2], f.distance);
            };
            for (int side = 0; side < 2; ++side) {
                const srm::FarPoints::Side &s = side ? fp.mesh : fp.reference;
                const char *what = side ? "rebuilt" : "input", *to = side ? "input surface" : "rebuilt surface";
                list(what, "vertices", "vertex", s.far_vertices, s.vertices_beyond, s.vertices, to);
                list(what, "face centres", "face", s.far_centres, s.centres_beyond, s.faces, to);
            }
        }
    }
    return 0;
}

}  // namespace cli
