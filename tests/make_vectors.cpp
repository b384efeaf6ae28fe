// make_vectors.cpp - writes spec/vectors/draco: Draco streams made by
// libdraco, with the expected decoder result in VECTORS. Run by
// "make vectors"; the output is committed and then frozen: tests compare
// against the files, not against libdraco.
#include <cstdio>
#include <memory>

#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "draco/metadata/geometry_metadata.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"
#include "draco_fixtures.hpp"
#include "vectors_common.h"

namespace {

const char *coding_word(int c) {
    switch (c) {
    case SRM_DRACO_CODING_TAGGED: return "tagged";
    case SRM_DRACO_CODING_RAW: return "raw";
    case SRM_DRACO_CODING_PLAIN: return "plain";
    default: return "none";
    }
}

struct Writer {
    std::string dir;
    std::FILE *list;

    void add(const std::string &name, const std::vector<uint8_t> &stream, const std::string &note) {
        srm::write_file(dir + "/" + name, stream);
        srm_draco_info info;
        srm_error e = srm_draco_probe(stream.data(), stream.size(), &info);
        srm_draco_mesh m;
        std::vector<uint8_t> ws;
        if (e == SRM_OK) {
            ws.resize(srm_draco_workspace_size(&info));
            e = srm_draco_decode(stream.data(), stream.size(), ws.data(), ws.size(), &m);
        }
        if (e != SRM_OK) {
            std::fprintf(list, "%-28s %-3d %s  # %s\n", name.c_str(), static_cast<int>(e), "-", note.c_str());
            std::printf("%-28s %5zu bytes  error %d: %s\n", name.c_str(), stream.size(), e, srm_error_string(e));
            return;
        }
        // Cross-check with libdraco before freezing anything.
        const srm::DracoReference ref = srm::decode_draco_reference(stream);
        std::vector<float> f(3 * static_cast<size_t>(m.info.num_points));
        srm_grid_to_float(&m.grid, m.positions, m.info.num_points, f.data());
        if (ref.indices.size() != 3 * static_cast<size_t>(m.info.num_faces) ||
            std::memcmp(ref.indices.data(), m.indices, ref.indices.size() * 4) != 0 ||
            std::memcmp(ref.grid.data(), m.positions, f.size() * 4) != 0 ||
            std::memcmp(ref.positions.data(), f.data(), f.size() * 4) != 0)
            throw srm::Error(name + ": the C99 decoder and libdraco disagree; no vector written");
        std::fprintf(list, "%-28s %-3d %u %u %u %s %s %d %08x %08x %08x  # %s\n", name.c_str(), 0, m.info.num_faces,
                     m.info.num_points, m.grid.bits, coding_word(m.info.index_coding),
                     coding_word(m.info.position_coding), m.info.prediction,
                     crc32_words(m.indices, 3 * static_cast<size_t>(m.info.num_faces)),
                     crc32_words(m.positions, f.size()), crc32_words(f.data(), f.size()), note.c_str());
        std::printf("%-28s %5zu bytes  %u faces, %u points, indices %s, positions %s\n", name.c_str(), stream.size(),
                    m.info.num_faces, m.info.num_points, coding_word(m.info.index_coding),
                    coding_word(m.info.position_coding));
    }
};

}  // namespace

// Chunks held per tree for a truncation rule: none, first, half, all.
uint32_t rule_chunks(const std::string &rule, uint32_t n) {
    if (rule == "none") return 0;
    if (rule == "first") return n ? 1 : 0;
    if (rule == "half") return (n + 1) / 2;
    return n;
}

void write_containers(const std::string &dir) {
    std::FILE *list = std::fopen((dir + "/VECTORS").c_str(), "w");
    if (!list) throw srm::Error("cannot write " + dir + "/VECTORS");
    std::fprintf(list,
                 "# Container test vectors (spec/container.md, section 10).\n"
                 "# file level rule vertices faces crc_grid crc_indices\n"
                 "# rule: chunks held per tree of n: none 0, first min(1, n), half ceil(n/2), all n.\n"
                 "# CRCs are CRC-32 of the grid positions and of the triangle indices, as\n"
                 "# little-endian 32-bit words.\n");
    struct Case {
        const char *file;
        srm::Mesh mesh;
        int base, levels;
        bool scaled;
    };
    const Case cases[] = {{"bumpy-l3.srm", srm::make_bumpy_sphere(3, 0.2f), 40, 3, true},
                          {"torus-unscaled.srm", srm::make_torus(24, 12, 1.0f, 0.4f), 64, 2, false},
                          {"field-boundary.srm", srm::make_height_field(16), 32, 3, true}};
    for (const Case &c : cases) {
        srm::EncodeOptions o;
        o.base_faces = c.base;
        o.levels = c.levels;
        o.scaled = c.scaled;
        const std::vector<uint8_t> file = srm::encode(c.mesh, o, nullptr);
        srm::write_file(dir + "/" + c.file, file);
        srm_info info;
        srm_read_header(file.data(), file.size(), &info);
        for (uint32_t level = info.levels - 1; level <= info.levels; ++level)
            for (const char *rule : {"none", "first", "half", "all"}) {
                std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, level));
                srm_decoder *d = nullptr;
                if (srm_decoder_init(&d, ws.data(), ws.size(), file.data(), file.size(), level) != SRM_OK)
                    throw srm::Error(std::string(c.file) + ": does not open");
                for (uint32_t k = 0; k < info.num_trees; ++k) {
                    srm_tree_info t;
                    srm_decoder_tree(d, k, &t);
                    const uint32_t want = rule_chunks(rule, t.num_chunks);
                    uint64_t bytes = 0;
                    for (uint32_t j = 0; j < want; ++j) {
                        uint32_t sz;
                        srm_decoder_chunk(d, k, j, &sz, nullptr, nullptr);
                        bytes += sz;
                    }
                    if (bytes && srm_decoder_feed(d, t.offset, file.data() + t.offset, bytes) != SRM_OK)
                        throw srm::Error("feed failed");
                }
                srm_mesh m;
                if (srm_decoder_reconstruct(d, &m) != SRM_OK) throw srm::Error("reconstruct failed");
                std::fprintf(list, "%-20s %u %-5s %u %u %08x %08x\n", c.file, level, rule, m.num_vertices, m.num_faces,
                             crc32_words(m.grid_positions, 3 * size_t(m.num_vertices)),
                             crc32_words(m.indices, 3 * size_t(m.num_faces)));
            }
        std::printf("%-28s %5zu bytes, %u levels, %u trees, %u chunks\n", c.file, file.size(), info.levels,
                    info.num_trees, info.num_chunks);
    }
    std::fclose(list);
}

// Two meshes as one, the second's vertices after the first's.
srm::Mesh concat(const srm::Mesh &a, const srm::Mesh &b) {
    srm::Mesh m = a;
    const uint32_t base = static_cast<uint32_t>(a.num_vertices());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (uint32_t i : b.indices) m.indices.push_back(i + base);
    return m;
}

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: %s DRACO_DIR [CONTAINER_DIR]\n", argv[0]);
        return 2;
    }
    try {
        if (argc == 3) write_containers(argv[2]);
        Writer w{argv[1], std::fopen((std::string(argv[1]) + "/VECTORS").c_str(), "w")};
        if (!w.list) throw srm::Error("cannot write VECTORS");
        std::fprintf(w.list,
                     "# Draco base-mesh test vectors (spec/base-mesh.md, section 7).\n"
                     "# file error [faces points bits index_coding position_coding prediction"
                     " crc_indices crc_grid crc_floats]\n"
                     "# error is the srm_error value (0 = decodes). CRCs are CRC-32 of the decoded\n"
                     "# arrays as little-endian 32-bit words: face indices, grid integers, floats.\n"
                     "# A coding is tagged, raw, plain or none (nothing coded). index_coding is the\n"
                     "# face indices' coding; for edgebreaker, the coding of the valence traversal's\n"
                     "# context symbols (the first context holding any), none for the standard one.\n");
        const srm::Mesh ico = srm::make_icosphere(2), torus = srm::make_torus(12, 8, 1.0f, 0.4f);
        const srm::Mesh rnd = srm::make_random_mesh(300, 500, 7);
        using O = srm::DracoOptions;
        // The sequential vectors, as profile 1 froze them.
        O seq;
        seq.method = O::Method::sequential;
        seq.prediction = O::Prediction::difference;
        O o = seq;
        o.quantization_bits = 11;
        w.add("ico-rans.drc", srm::encode_draco(ico, o), "icosphere, compressed indices, difference");
        o.prediction = O::Prediction::none;
        w.add("ico-nopred.drc", srm::encode_draco(ico, o), "icosphere, prediction none");
        o = seq;
        o.quantization_bits = 8;
        o.compress_connectivity = false;
        o.prediction = O::Prediction::none;
        o.entropy_code_positions = false;
        w.add("torus-plain.drc", srm::encode_draco(torus, o), "8-bit indices, plain 1-byte positions");
        o = seq;
        o.quantization_bits = 20;
        o.compress_connectivity = false;
        o.entropy_code_positions = false;
        w.add("random-plain-u16.drc", srm::encode_draco(rnd, o), "16-bit indices, plain 3-byte positions");
        o.compress_connectivity = true;
        o.entropy_code_positions = true;
        w.add("random-tagged.drc", srm::encode_draco(rnd, o), "tagged indices and positions");
        o = seq;
        o.quantization_bits = 18;
        w.add("torus-raw-indices.drc", srm::encode_draco(srm::make_torus(16, 10, 1.0f, 0.4f), o),
              "raw-rANS indices");
        o = seq;
        o.quantization_bits = 20;
        o.speed = 10;
        o.quantization_bits = 16;
        w.add("random-speed10.drc", srm::encode_draco(rnd, o), "speed 10");

        // Edgebreaker (profile 2): both traversals, every prediction, a
        // boundary, handles (topology splits), several pieces.
        const srm::Mesh field = srm::make_height_field(8), ring = srm::make_torus(10, 6, 1.0f, 0.4f);
        const srm::Mesh pieces = concat(concat(srm::make_icosphere(1), ring), field);
        o = O();
        o.quantization_bits = 11;
        w.add("eb-ico-standard.drc", srm::encode_draco(ico, o), "edgebreaker, standard, parallelogram");
        o.traversal = O::Traversal::valence;
        w.add("eb-torus-valence.drc", srm::encode_draco(ring, o), "valence, parallelogram, genus 1");
        o.prediction = O::Prediction::multi_parallelogram;
        o.quantization_bits = 14;
        w.add("eb-field-multi.drc", srm::encode_draco(field, o), "valence, constrained multi-parallelogram, boundary");
        o = O();
        o.prediction = O::Prediction::difference;
        o.quantization_bits = 16;
        w.add("eb-pieces-difference.drc", srm::encode_draco(pieces, o), "three pieces, difference");
        o = O();
        o.speed = 0;
        o.prediction = O::Prediction::multi_parallelogram;
        o.traversal = O::Traversal::valence;
        o.quantization_bits = 20;
        w.add("eb-pieces-degree.drc", srm::encode_draco(pieces, o), "prediction-degree order, multi-parallelogram");
        o = O();
        o.prediction = O::Prediction::none;
        o.entropy_code_positions = false;
        o.quantization_bits = 8;
        w.add("eb-ring-plain.drc", srm::encode_draco(ring, o), "no prediction, plain positions");
        // libdraco's own choices at speed 5 (this was x-edgebreaker.drc in profile 1).
        w.add("eb-ico-libdraco.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_EDGEBREAKER_ENCODING, 11), "libdraco defaults");

        // Valid Draco, outside the profile.
        {
            // The deprecated predictive traversal: a valid stream with its
            // traversal byte changed, enough for the profile's check.
            std::vector<uint8_t> s = srm::encode_draco(ring, O());
            s[11] = 1;
            w.add("x-eb-predictive.drc", s, "predictive edgebreaker traversal");
        }
        w.add("x-point-cloud.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 11, true), "point cloud");
        w.add("x-normals.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, true), draco::MESH_SEQUENTIAL_ENCODING, 11), "POSITION and NORMAL");
        w.add("x-generic.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false, draco::GeometryAttribute::GENERIC), draco::MESH_SEQUENTIAL_ENCODING, 11), "GENERIC attribute only");
        w.add("x-float.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 0), "unquantized floats");
        w.add("x-bits7.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 7), "7-bit quantization");
        {
            auto dm = fixtures::to_draco_mesh(ico, false);
            auto md = std::make_unique<draco::GeometryMetadata>();
            md->AddEntryString("name", "icosphere");
            dm->AddMetadata(std::move(md));
            w.add("x-metadata.drc", fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, 11), "geometry metadata");
        }
        {
            std::vector<uint8_t> s = srm::encode_draco(ico, seq);
            s[6] = 1;  // minor version 2.1
            w.add("x-version-2-1.drc", s, "header says 2.1");
        }
        std::fclose(w.list);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "make_vectors: %s\n", e.what());
        return 1;
    }
    return 0;
}
