// cmd_encode.cpp - "srmesh encode": a mesh file to a container.
#include <cstdio>

#include "cli.hpp"

namespace cli {

static const char kHelp[] =
    "usage: srmesh encode (MESH | --generate bumpy|torus|icosphere|field|box|torus-1m) -o OUT.srm [options]\n"
    "\n"
    "Turns a mesh (PLY, OBJ, STL, OFF, .m, glTF, GLB, npm .js module) into an srmesh container:\n"
    "a Draco base mesh, a semi-regular mesh fitted to the input, its wavelets\n"
    "coded as one progressive SPIHT stream per segment (a few base edges), cut\n"
    "into quality layers, each with an index part of exact distortions before\n"
    "its chunks. Progress goes to stderr.\n"
    "\n"
    "options:\n"
    "  -o FILE            output container (required)\n"
    "  --base-faces N     faces of the base mesh (default: the largest whose head, header +\n"
    "                     base + index part 0, costs at most a quarter bit per input vertex,\n"
    "                     16 faces at least, input faces / 32 within 64..512 at most; grown\n"
    "                     fourfold, twice at most, while the fit misses --fit-target and\n"
    "                     the head stays within that budget; then doubled, up to that\n"
    "                     most, while the larger base needs fewer bytes for the same\n"
    "                     distances to the input, on average over its prefixes; one\n"
    "                     ahead by under 1 % is kept and ends the doubling)\n"
    "  --levels L         subdivision levels 1..8 (default: added while the fit gains, see --fit-target)\n"
    "  --grid-bits B      integer grid bits 8..20 (default 14)\n"
    "  --base-bits B      the base mesh's quantization bits: the grid's or up to 8 fewer\n"
    "                     (default: the grid's less 2, at least 8)\n"
    "  --wavelets W       frame (three values in the local frame of the coarse surface:\n"
    "                     normal, along the edge, across it), vector (magnitude and\n"
    "                     direction in the grid's axes) or best (default: both coded, and\n"
    "                     the one kept whose prefixes come closer to the input)\n"
    "  --dir-bits B       vector wavelets: direction bits per axis at most, 1..12 (default 12)\n"
    "  --tangent-shift T  frame wavelets: code the values along the surface 2^T times\n"
    "                     coarser than the normal one, T bit planes later, 0..3 (default 2)\n"
    "  --no-scaling       do not scale wavelets by sqrt(W_l) (the paper's ref. [9] baseline)\n"
    "  --no-single-rate   do not code the input single-rate with libdraco (8 to 16 bits) to say\n"
    "                     what the container needs for as close, and whether one such file\n"
    "                     would serve better\n"
    "  --segment-trees N  trees (base edges) per segment, 1..255 (default 16)\n"
    "  --layer-ratio R    each layer adds R times the bytes of the one before, the first\n"
    "                     a tenth of the head or so (default 2^(1/3), about 1.26)\n"
    "  --repair N         at most N passes moving vertices of flipped faces (default 20)\n"
    "  --placement P      where new vertices go: normal (where the normal through their\n"
    "                     prediction meets the surface; default) or midpoint (their parents'\n"
    "                     midpoint in the parameter domain)\n"
    "  --relax N          N passes evening out the vertices in the parameter domain (default 0)\n"
    "  --reach N          N passes moving the last two levels' vertices across the surface\n"
    "                     towards the input points their triangles cut past (default 2; 0: none)\n"
    "  --creases C        keep (the input's crease lines as base edges, which the\n"
    "                     prediction does not smooth across), ignore, or best (default:\n"
    "                     where the mesh has creases, both coded and the one kept whose\n"
    "                     prefixes come closer to the input)\n"
    "  --fit-target DB    automatic levels: add levels until the fitted mesh is within DB dB\n"
    "                     PSNR of the input, while a level gains 1.5 dB (default 70)\n"
    "  --ceiling DB       automatic levels: where the fit is below DB dB, also code one\n"
    "                     level more and keep it if it needs fewer bytes for the same\n"
    "                     distances (default 85; 0: never)\n"
    "  --threads N        threads, 1..1024 (default: one per core); the container is the\n"
    "                     same for any N\n"
    "  --quiet            no progress\n";

static void print_progress(void *, const char *line) { std::fprintf(stderr, "encode %s\n", line); }

int cmd_encode(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    srm::EncodeOptions o;
    const std::string out = args.value("-o", "");
    o.base_faces = static_cast<int>(args.integer("--base-faces", 0, 4, 10000000));
    o.levels = static_cast<int>(args.integer("--levels", 0, 1, 8));
    o.grid_bits = static_cast<int>(args.integer("--grid-bits", 14, 8, 20));
    o.base_bits = static_cast<int>(args.integer("--base-bits", 0, 8, 20));
    o.dir_bits = static_cast<int>(args.integer("--dir-bits", 12, 1, 12));
    o.tangent_shift = static_cast<int>(args.integer("--tangent-shift", 2, 0, 3));
    const std::string wavelets = args.value("--wavelets", "best");
    if (wavelets != "best" && wavelets != "frame" && wavelets != "vector")
        throw UsageError("--wavelets is best, frame or vector, not '" + wavelets + "'");
    o.wavelets = wavelets == "frame"    ? srm::EncodeOptions::Wavelets::frame
                 : wavelets == "vector" ? srm::EncodeOptions::Wavelets::vector
                                        : srm::EncodeOptions::Wavelets::best;
    o.scaled = !args.has("--no-scaling");
    o.single_rate_check = !args.has("--no-single-rate");
    o.segment_trees = static_cast<int>(args.integer("--segment-trees", 0, 1, 255));
    o.layer_ratio = args.number("--layer-ratio", 0, 1.01, 100);
    o.repair_passes = static_cast<int>(args.integer("--repair", 20, 0, 1000));
    o.relax_passes = static_cast<int>(args.integer("--relax", 0, 0, 100));
    o.reach_passes = static_cast<int>(args.integer("--reach", 2, 0, 100));
    const std::string placement = args.value("--placement", "normal");
    if (placement != "normal" && placement != "midpoint")
        throw UsageError("--placement is normal or midpoint, not '" + placement + "'");
    o.normal_placement = placement == "normal";
    o.fit_target_db = args.number("--fit-target", 70, 0, 400);
    o.ceiling_db = args.number("--ceiling", 85, 0, 400);
    const std::string creases = args.value("--creases", "best");
    if (creases != "best" && creases != "keep" && creases != "ignore")
        throw UsageError("--creases is best, keep or ignore, not '" + creases + "'");
    o.creases = creases == "keep"     ? srm::EncodeOptions::Creases::keep
                : creases == "ignore" ? srm::EncodeOptions::Creases::ignore
                                      : srm::EncodeOptions::Creases::best;
    o.threads = static_cast<int>(args.integer("--threads", 0, 1, 1024));
    if (!args.has("--quiet")) o.progress = print_progress;
    // Options, the output and the input before any fitting.
    if (out.empty()) throw UsageError("give the output file with -o");
    srm::check_options(o);
    check_output(out);
    std::string label;
    const srm::Mesh mesh = input_mesh(args, &label);
    srm::EncodeReport r;
    const std::vector<uint8_t> file = srm::encode(mesh, o, &r);
    srm::write_file(out, file);
    std::printf("input        %s: %zu vertices, %zu faces after cleaning\n", label.c_str(), r.input_vertices,
                r.input_faces);
    std::printf("cleaning     %s\n", r.cleaning.c_str());
    std::printf("base mesh    %zu vertices, %zu faces, %zu bytes\n", r.base_vertices, r.base_faces, r.base_bytes);
    if (r.crease_edges) std::printf("creases      %zu base edges\n", r.crease_edges);
    std::printf("semi-regular %zu levels: %zu vertices, %zu faces\n", r.levels, r.vertices, r.faces);
    // Its Hausdorff distance from fewer points than the full rate's: a
    // sampled maximum is at most the true one, so the PSNR at least.
    std::printf("fitted mesh  %.1f dB RMS, Hausdorff %.1f dB or less (every vertex and 50,000 points a side); "
                "%zu faces flipped, %zu degenerate\n",
                r.remesh_psnr, r.remesh_psnr_hausdorff, r.remesh_flipped, r.remesh_degenerate);
    std::printf("placement    %zu vertices through the surface map, %zu outside it (%zu input vertices clamped)\n",
                r.fit_mapped, r.fit_unmapped, r.map_clamped);
    std::printf("full rate    RMS %.4g (%.1f dB), Hausdorff %.4g (%.1f dB) over diagonal %.4g\n", r.fit_rms,
                r.fit_psnr, r.fit_hausdorff, r.fit_psnr_hausdorff, r.bbox_diagonal);
    std::printf("faces        %zu flipped against the input, %zu against their base face, %zu degenerate\n",
                r.flipped_faces, r.flipped_base, r.degenerate_faces);
    std::printf("wavelets     %s\n", r.frame ? "in local frames" : "as vectors");
    for (size_t l = 0; l < r.wavelet_energy.size(); ++l)
        std::printf("level %zu      %zu non-zero wavelets, energy %.4g (grid units^2), %.0f %% off the local normal\n", l + 1,
                    r.wavelets_nonzero[l], r.wavelet_energy[l],
                    r.wavelet_energy[l] > 0 ? 100 * r.wavelet_tangential[l] / r.wavelet_energy[l] : 0.0);
    std::printf("container    %zu bytes: head %zu (header %zu, base %zu, index part 0 %zu), index %zu (%.1f%%), "
                "chunks %zu\n",
                r.file_bytes, r.head_bytes, r.header_bytes, r.base_bytes, r.part0_bytes, r.index_bytes,
                100.0 * r.index_bytes / r.file_bytes, r.stream_bytes);
    std::printf("segments     %zu of %zu trees each (%zu trees), %zu layers, %zu chunks\n", r.segments, r.segment_trees,
                r.trees, r.layers, r.chunks);
    std::printf("head         %.3f bits per input vertex\n", 8.0 * r.head_bytes / r.input_vertices);
    std::printf("rate         %.2f bits per input vertex at full rate\n", 8.0 * r.file_bytes / r.input_vertices);
    if (!r.single_rate.empty()) {
        std::printf("single-rate  libdraco of the input at");
        for (const auto &p : r.single_rate) std::printf(" %d", p.bits);
        std::printf(" bits: %zu", r.single_rate[0].bytes);
        for (size_t i = 1; i < r.single_rate.size(); ++i) std::printf(" / %zu", r.single_rate[i].bytes);
        std::printf(" bytes, %.1f", r.single_rate[0].psnr);
        for (size_t i = 1; i < r.single_rate.size(); ++i) std::printf(" / %.1f", r.single_rate[i].psnr);
        std::printf(" dB RMS;\n             the container's prefixes need");
        for (size_t i = 0; i < r.single_rate.size(); ++i) {
            const double b = r.single_rate[i].container_bytes;
            std::printf(i ? " / " : " ");
            if (b > 0) std::printf("%.0f", b);
            else std::printf("never");
        }
        std::printf(" bytes for as close\n");
        if (r.single_rate_better)
            std::printf("note         each libdraco file above is closer to the input than any prefix of the container\n"
                        "             of its size: a client that can fetch one of them whole is better served by it;\n"
                        "             below %zu bytes the container is what there is\n",
                        r.single_rate[0].bytes);
    }
    std::printf("time         %.2f s\n", r.seconds);
    std::printf("written      %s\n", out.c_str());
    return 0;
}

}  // namespace cli
