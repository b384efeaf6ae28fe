// cmd_draco.cpp - "srmesh draco": the base-mesh profile, end to end.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "cli.hpp"
#include "srmesh.h"

namespace cli {

static const char *coding_name(int c) {
    switch (c) {
    case SRM_DRACO_CODING_TAGGED: return "tagged rANS";
    case SRM_DRACO_CODING_RAW: return "raw rANS";
    case SRM_DRACO_CODING_PLAIN: return "plain integers";
    default: return "empty";
    }
}

static const char kHelp[] =
    "usage: srmesh draco (MESH | --generate torus|icosphere|random) [options]\n"
    "\n"
    "Codes the mesh as the srmesh base-mesh profile (Draco 2.2, edgebreaker or\n"
    "sequential, quantized positions) with libdraco, decodes the stream with\n"
    "the C99 decoder and with libdraco, and checks that both give the same\n"
    "faces and the same integer and float positions.\n"
    "\n"
    "options:\n"
    "  --faces N          simplify to at most N faces first (meshoptimizer)\n"
    "  --bits B           quantization bits, 8..20 (default 14)\n"
    "  --method M         edgebreaker (default) or sequential\n"
    "  --traversal T      edgebreaker symbols: standard (default) or valence\n"
    "  --prediction P     parallelogram (edgebreaker default), multi\n"
    "                     (constrained multi-parallelogram), difference\n"
    "                     (sequential default) or none\n"
    "  --raw-indices      sequential: store face indices as plain integers\n"
    "  --no-prediction    same as --prediction none\n"
    "  --plain-positions  store positions as plain integers, not rANS\n"
    "  --speed S          libdraco speed 0..10 (default 5)\n"
    "  -o FILE            also write the Draco stream to FILE\n";

int cmd_draco(Args args) {
    if (args.has("--help") || args.has("-h")) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    srm::DracoOptions o;
    const long faces = args.integer("--faces", 0, 1, 100000000);
    o.quantization_bits = static_cast<int>(args.integer("--bits", 14, 8, 20));
    o.compress_connectivity = !args.has("--raw-indices");
    const std::string method = args.value("--method", "edgebreaker");
    if (method == "sequential") o.method = srm::DracoOptions::Method::sequential;
    else if (method != "edgebreaker") throw UsageError("--method: edgebreaker or sequential");
    const std::string traversal = args.value("--traversal", "standard");
    if (traversal == "valence") o.traversal = srm::DracoOptions::Traversal::valence;
    else if (traversal != "standard") throw UsageError("--traversal: standard or valence");
    const std::string pred = args.value("--prediction", args.has("--no-prediction") ? "none"
                                                        : method == "sequential" ? "difference" : "parallelogram");
    if (pred == "none") o.prediction = srm::DracoOptions::Prediction::none;
    else if (pred == "difference") o.prediction = srm::DracoOptions::Prediction::difference;
    else if (pred == "parallelogram") o.prediction = srm::DracoOptions::Prediction::parallelogram;
    else if (pred == "multi") o.prediction = srm::DracoOptions::Prediction::multi_parallelogram;
    else throw UsageError("--prediction: parallelogram, multi, difference or none");
    o.entropy_code_positions = !args.has("--plain-positions");
    o.speed = static_cast<int>(args.integer("--speed", 5, 0, 10));
    if (method == "sequential" && (pred == "parallelogram" || pred == "multi"))
        throw UsageError("--prediction " + pred + " needs --method edgebreaker");
    const std::string out = args.value("-o", "");
    if (!out.empty()) check_output(out);
    std::string label;
    srm::Mesh mesh = input_mesh(args, &label);
    std::printf("input      %s: %zu vertices, %zu faces\n", label.c_str(), mesh.num_vertices(), mesh.num_faces());
    if (faces > 0) {
        mesh = srm::simplify(mesh, static_cast<size_t>(faces));
        std::printf("simplified to %zu vertices, %zu faces\n", mesh.num_vertices(), mesh.num_faces());
    }

    const std::vector<uint8_t> stream = srm::encode_draco(mesh, o);
    if (!out.empty()) srm::write_file(out, stream);
    std::printf("stream     %zu bytes (%.2f bits per vertex)%s%s\n", stream.size(),
                8.0 * static_cast<double>(stream.size()) / static_cast<double>(mesh.num_vertices()),
                out.empty() ? "" : ", written to ", out.c_str());

    srm_draco_info info;
    srm_error e = srm_draco_probe(stream.data(), stream.size(), &info);
    if (e != SRM_OK) throw srm::Error(std::string("C99 decoder, probe: ") + srm_error_string(e));
    std::vector<uint8_t> ws(srm_draco_workspace_size(&info));
    srm_draco_mesh dm;
    const double t0 = seconds_now();
    e = srm_draco_decode(stream.data(), stream.size(), ws.data(), ws.size(), &dm);
    const double t1 = seconds_now();
    if (e != SRM_OK) throw srm::Error(std::string("C99 decoder: ") + srm_error_string(e));
    const bool eb = dm.info.method == 1;
    std::printf("decoded    %u faces, %u points, Draco %u.%u %s\n", dm.info.num_faces, dm.info.num_points,
                dm.info.version_major, dm.info.version_minor,
                !eb ? "sequential" : dm.info.traversal == 2 ? "edgebreaker, valence traversal" : "edgebreaker, standard traversal");
    const int p = dm.info.prediction;
    std::printf("coding     indices: %s; positions: %s, prediction %s%s\n", eb ? "edgebreaker" : coding_name(dm.info.index_coding),
                coding_name(dm.info.position_coding),
                p == 0 ? "difference (wrap)" : p == 1 ? "parallelogram (wrap)" : p == 4 ? "constrained multi-parallelogram (wrap)" : "none",
                eb ? (dm.info.sequencer == 1 ? ", prediction-degree order" : ", depth-first order") : "");
    std::printf("grid       %u bits, origin (%g, %g, %g), range %g\n", dm.grid.bits, dm.grid.origin[0],
                dm.grid.origin[1], dm.grid.origin[2], dm.grid.range);
    std::printf("workspace  %zu bytes (%.1f per vertex)\n", ws.size(),
                static_cast<double>(ws.size()) / static_cast<double>(dm.info.num_points ? dm.info.num_points : 1));
    std::printf("time       C99 decoder %.3f ms (one run; 'make bench' measures properly)\n", (t1 - t0) * 1e3);

    std::vector<float> f(3 * static_cast<size_t>(dm.info.num_points));
    srm_grid_to_float(&dm.grid, dm.positions, dm.info.num_points, f.data());
    bool ok = true;
    try {
        const srm::DracoReference ref = srm::decode_draco_reference(stream);
        const bool same_faces = ref.indices.size() == 3 * static_cast<size_t>(dm.info.num_faces) &&
                                std::memcmp(ref.indices.data(), dm.indices, ref.indices.size() * 4) == 0;
        const bool same_grid = ref.grid.size() == f.size() && std::memcmp(ref.grid.data(), dm.positions, f.size() * 4) == 0;
        const bool same_floats = ref.positions.size() == f.size() && std::memcmp(ref.positions.data(), f.data(), f.size() * 4) == 0;
        std::printf("libdraco   faces %s, integer positions %s, float positions %s\n", same_faces ? "identical" : "DIFFER",
                    same_grid ? "identical" : "DIFFER", same_floats ? "identical" : "DIFFER");
        ok = same_faces && same_grid && same_floats;
    } catch (const srm::Error &err) {
        // libdraco 1.5.5 wants 3 bytes per face after the counts and so
        // rejects well-compressed streams written by its own encoder
        // (spec/base-mesh.md, "Where libdraco differs"). Check against the
        // input mesh instead: same faces, positions within half a grid step.
        std::printf("libdraco   rejects its own stream (%s)\n", err.what());
        const double step = dm.grid.range / ((1u << dm.grid.bits) - 1u);
        double worst = 0;
        for (size_t i = 0; i < f.size(); ++i)
            worst = std::max(worst, std::abs(static_cast<double>(f[i]) - mesh.positions[i]));
        if (eb) return 1;  // (only the sequential method keeps the input's order)
        const bool same_faces = mesh.indices.size() == 3 * static_cast<size_t>(dm.info.num_faces) &&
                                std::memcmp(mesh.indices.data(), dm.indices, mesh.indices.size() * 4) == 0;
        std::printf("input      faces %s, largest position error %.3f grid steps (0.5 at most expected)\n",
                    same_faces ? "identical" : "DIFFER", worst / step);
        ok = same_faces && worst <= 0.5001 * step;
    }
    return ok ? 0 : 1;
}

}  // namespace cli
