// test_conformance.cpp - the C99 Draco decoder against libdraco.
//
// Every mesh in ../shared/meshes (full size and simplified to 100, 1000 and
// 5000 faces) and a few generated ones are coded with libdraco in the
// profile at several quantization depths and option sets. Each stream is
// decoded by libdraco and by srm_draco_decode; faces, integer positions and
// float positions must be identical. Streams outside the profile must get
// the error code that names the feature.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "draco/metadata/geometry_metadata.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"
#include "draco_fixtures.hpp"

// cmocka last: its macros (fail, skip) would clash with the C++ headers.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

namespace {

const char *kMeshDir = "../shared/meshes";

struct Decoded {
    srm_error error = SRM_OK;
    srm_draco_mesh mesh{};
    std::vector<uint8_t> workspace;
    std::vector<float> floats;
};

Decoded decode_ours(const std::vector<uint8_t> &stream) {
    Decoded d;
    // An exact-size copy, so ASan sees any read past the end.
    std::unique_ptr<uint8_t[]> copy(new uint8_t[stream.size()]);
    std::memcpy(copy.get(), stream.data(), stream.size());
    srm_draco_info info;
    d.error = srm_draco_probe(copy.get(), stream.size(), &info);
    if (d.error != SRM_OK) return d;
    d.workspace.resize(srm_draco_workspace_size(&info));
    d.error = srm_draco_decode(copy.get(), stream.size(), d.workspace.data(), d.workspace.size(), &d.mesh);
    if (d.error == SRM_OK) {
        d.floats.resize(3 * static_cast<size_t>(d.mesh.info.num_points));
        srm_grid_to_float(&d.mesh.grid, d.mesh.positions, d.mesh.info.num_points, d.floats.data());
    }
    return d;
}

struct Tally {
    int cases = 0, identical = 0, libdraco_rejects = 0, edgebreaker = 0, difference_fallbacks = 0;
    std::set<std::string> codings;
    size_t largest_faces = 0;
    std::string largest;
} g_tally;

const char *coding_word(int c) {
    switch (c) {
    case SRM_DRACO_CODING_TAGGED: return "tagged";
    case SRM_DRACO_CODING_RAW: return "raw";
    case SRM_DRACO_CODING_PLAIN: return "plain";
    default: return "none";
    }
}

using O = srm::DracoOptions;

int prediction_id(O::Prediction p) {
    switch (p) {
    case O::Prediction::none: return -2;
    case O::Prediction::difference: return 0;
    case O::Prediction::parallelogram: return 1;
    default: return 4;
    }
}

std::string describe(const O &o) {
    static const char *pred[] = {"none", "difference", "parallelogram", "multi"};
    std::string s = std::to_string(o.quantization_bits) + "b ";
    if (o.method == O::Method::sequential) return s + "sequential " + pred[static_cast<int>(o.prediction)];
    return s + (o.traversal == O::Traversal::valence ? "valence " : "standard ") + pred[static_cast<int>(o.prediction)] +
           " speed " + std::to_string(o.speed);
}

// One mesh, one option set: code, decode twice, compare.
void check_case(const std::string &name, const srm::Mesh &mesh, const O &o) {
    const std::vector<uint8_t> stream = srm::encode_draco(mesh, o);
    const Decoded d = decode_ours(stream);
    const std::string what = name + " " + describe(o);
    if (d.error != SRM_OK) fail_msg("%s: C99 decoder fails: %s", what.c_str(), srm_error_string(d.error));
    const srm_draco_mesh &m = d.mesh;
    const bool eb = o.method == O::Method::edgebreaker;
    ++g_tally.cases;
    if (mesh.num_faces() > g_tally.largest_faces) {
        g_tally.largest_faces = mesh.num_faces();
        g_tally.largest = name;
    }
    assert_int_equal(m.info.method, eb ? 1 : 0);
    assert_int_equal(m.grid.bits, o.quantization_bits);
    assert_int_equal(m.info.position_coding == SRM_DRACO_CODING_PLAIN, !o.entropy_code_positions);
    if (eb) {
        ++g_tally.edgebreaker;
        assert_int_equal(m.info.traversal, o.traversal == O::Traversal::valence ? 2 : 0);
        assert_int_equal(m.info.sequencer, o.speed == 0 ? 1 : 0);
        // libdraco falls back to difference where it cannot build a mesh
        // prediction; count those.
        if (m.info.prediction != prediction_id(o.prediction)) {
            assert_int_equal(m.info.prediction, 0);
            ++g_tally.difference_fallbacks;
        }
        g_tally.codings.insert(std::string("eb:") + (m.info.traversal == 2 ? "valence" : "standard"));
        g_tally.codings.insert("eb-prediction:" + std::to_string(m.info.prediction));
        g_tally.codings.insert(std::string("eb-order:") + (m.info.sequencer ? "degree" : "depth-first"));
        g_tally.codings.insert(std::string("eb-positions:") + coding_word(m.info.position_coding));
        if (m.info.num_topology_splits) g_tally.codings.insert("eb:topology-splits");
        // Edgebreaker renumbers; the counts stay for these clean inputs.
        assert_int_equal(m.info.num_faces, mesh.num_faces());
    } else {
        g_tally.codings.insert(std::string("indices:") + coding_word(m.info.index_coding));
        g_tally.codings.insert(std::string("positions:") + coding_word(m.info.position_coding));
        // The sequential method keeps the input's order: compare with it too.
        assert_int_equal(m.info.num_faces, mesh.num_faces());
        assert_int_equal(m.info.num_points, mesh.num_vertices());
        assert_memory_equal(m.indices, mesh.indices.data(), mesh.indices.size() * 4);
        assert_int_equal(m.info.index_coding == SRM_DRACO_CODING_PLAIN, !o.compress_connectivity);
        assert_int_equal(m.info.prediction, prediction_id(o.prediction));
        const double step = static_cast<double>(m.grid.range) / ((1u << m.grid.bits) - 1u);
        for (size_t i = 0; i < d.floats.size(); ++i) {
            const double err = std::abs(static_cast<double>(d.floats[i]) - mesh.positions[i]);
            // Half a step, plus a few float ulps of the extent for libdraco's
            // single-precision quantizer.
            if (err > 0.5 * step + 1e-6 * (m.grid.range + std::abs(m.grid.origin[i % 3])))
                fail_msg("%s: position %zu is %g grid steps from the input", what.c_str(), i / 3, err / step);
        }
    }

    srm::DracoReference ref;
    try {
        ref = srm::decode_draco_reference(stream);
    } catch (const srm::Error &) {
        // libdraco 1.5.5 rejects some sequential streams of its own encoder:
        // it demands 3 bytes per face after the counts (too much for
        // well-compressed indices) and at most 3 points per face. Make sure
        // one of those is the reason; the checks against the input above
        // still hold.
        if (eb) fail_msg("%s: libdraco rejects its own edgebreaker stream", what.c_str());
        ++g_tally.libdraco_rejects;
        auto varint_len = [](size_t v) { size_t n = 1; while (v >= 0x80) { v >>= 7; ++n; } return n; };
        const size_t left = stream.size() - 11 - varint_len(mesh.num_faces()) - varint_len(mesh.num_vertices());
        assert_true(mesh.num_faces() > left / 3 || mesh.num_vertices() > 3 * mesh.num_faces());
        return;
    }
    assert_int_equal(ref.indices.size(), 3 * static_cast<size_t>(m.info.num_faces));
    assert_memory_equal(ref.indices.data(), m.indices, ref.indices.size() * 4);
    assert_int_equal(ref.grid.size(), d.floats.size());
    assert_memory_equal(ref.grid.data(), m.positions, ref.grid.size() * 4);
    // Bit-identical floats, not merely close ones.
    assert_memory_equal(ref.positions.data(), d.floats.data(), d.floats.size() * 4);
    ++g_tally.identical;
}

// The option sets: every coding path of the profile, at several depths.
// Sequential: the four codings; edgebreaker: both traversals with both
// parallelogram predictions at every depth, and the rest in rotation; above
// 6,000 faces two option sets at 8, 14 and 20 bits, and for the largest
// meshes standard/parallelogram at 14 and valence/multi at 20 bits.
void check_mesh(const std::string &name, const srm::Mesh &mesh, bool thorough) {
    static const int kBits[] = {8, 11, 14, 17, 20};
    int turn = 0;
    for (int bits : kBits) {
        for (int combo = 0; combo < 4; ++combo) {
            if (!thorough && combo % 2 == 1) continue;
            O o;
            o.method = O::Method::sequential;
            o.quantization_bits = bits;
            o.compress_connectivity = combo != 1;
            o.prediction = combo != 2 ? O::Prediction::difference : O::Prediction::none;
            o.entropy_code_positions = combo != 3;
            o.speed = (bits + combo) % 3 == 0 ? 10 : (bits + combo) % 3 == 1 ? 5 : 0;
            check_case(name, mesh, o);
        }
        // (Above a few thousand faces: edgebreaker at three depths and two
        // option sets, which keeps the test quick.)
        const bool eb_all = thorough && mesh.num_faces() <= 6000;
        const int eb_sets = eb_all ? 4 : thorough ? ((bits - 8) % 6 == 0 ? 2 : 0) : bits == 14 || bits == 20 ? 1 : 0;
        for (int combo = bits == 20 && !thorough; combo < eb_sets + (bits == 20 && !thorough); ++combo, ++turn) {
            O o;
            o.quantization_bits = bits;
            o.traversal = combo % 2 ? O::Traversal::valence : O::Traversal::standard;
            o.prediction = combo < 2 ? O::Prediction::parallelogram : O::Prediction::multi_parallelogram;
            if (!eb_all && combo == 1) o.prediction = O::Prediction::multi_parallelogram;
            o.speed = turn % 4 == 0 ? 0 : turn % 4 == 1 ? 5 : turn % 4 == 2 ? 1 : 8;
            if (!thorough) o.speed = 5;  // (speed 0 is slow to encode on large meshes)
            check_case(name, mesh, o);
        }
        if (eb_all) {
            O o;
            o.quantization_bits = bits;
            o.prediction = bits % 2 ? O::Prediction::difference : O::Prediction::none;
            o.entropy_code_positions = bits != 14;
            o.traversal = bits > 14 ? O::Traversal::valence : O::Traversal::standard;
            o.speed = bits == 20 ? 10 : 3;
            check_case(name, mesh, o);
        }
    }
}

using fixtures::concat;

std::vector<std::string> shared_meshes() {
    std::vector<std::string> files;
    DIR *dir = opendir(kMeshDir);
    if (!dir) return files;
    while (dirent *e = readdir(dir)) {
        const std::string n = e->d_name;
        static const char *exts[] = {".obj", ".ply", ".off", ".glb", ".m", ".stl", ".gltf"};
        for (const char *x : exts)
            if (n.size() > std::strlen(x) && n.compare(n.size() - std::strlen(x), std::strlen(x), x) == 0)
                files.push_back(std::string(kMeshDir) + "/" + n);
    }
    closedir(dir);
    std::sort(files.begin(), files.end());
    return files;
}

void test_shared_meshes(void **) {
    if (shared_meshes().empty()) {  // (no live C++ objects across skip())
        std::printf("  %s not found: shared meshes skipped\n", kMeshDir);
        skip();
    }
    const std::vector<std::string> files = shared_meshes();
    for (const std::string &f : files) {
        const srm::Mesh full = srm::load_mesh(f);
        check_mesh(f, full, full.num_faces() <= 25000);
        for (size_t target : {100, 1000, 5000}) {
            if (target >= full.num_faces()) continue;
            const srm::Mesh s = srm::simplify(full, target);
            // meshoptimizer may stop above the target where borders block it.
            assert_true(s.num_faces() > 0 && s.num_faces() < full.num_faces());
            check_mesh(f + "@" + std::to_string(target), s, true);
        }
    }
}

void test_generated_meshes(void **) {
    check_mesh("icosphere", srm::make_icosphere(4), true);
    check_mesh("torus", srm::make_torus(64, 32, 1.0f, 0.3f), true);
    check_mesh("random", srm::make_random_mesh(5000, 10000, 3), true);
    // Several pieces: closed, genus 1, open; and a tiny one of each kind.
    check_mesh("pieces", concat(concat(srm::make_icosphere(3), srm::make_torus(24, 12, 1.0f, 0.4f)),
                                srm::make_height_field(20)), true);
    check_mesh("tiny pieces", concat(concat(srm::make_icosphere(0), srm::make_torus(3, 3, 1.0f, 0.4f)),
                                     srm::make_height_field(1)), true);
    // 65536 points or more switch plain indices to varints.
    O o;
    o.method = O::Method::sequential;
    o.prediction = O::Prediction::difference;
    o.quantization_bits = 8;
    o.compress_connectivity = false;
    check_case("random 70000 points", srm::make_random_mesh(70000, 25000, 4), o);
}

void test_every_coding_was_exercised(void **) {
    for (const char *c : {"indices:tagged", "indices:raw", "indices:plain", "positions:tagged", "positions:raw",
                          "positions:plain", "eb:standard", "eb:valence", "eb:topology-splits", "eb-prediction:-2",
                          "eb-prediction:0", "eb-prediction:1", "eb-prediction:4", "eb-order:depth-first",
                          "eb-order:degree", "eb-positions:tagged", "eb-positions:raw", "eb-positions:plain"})
        if (!g_tally.codings.count(c)) fail_msg("no case exercised %s", c);
    std::printf("  %d cases (%d edgebreaker), %d identical to libdraco, %d rejected by libdraco itself (checked "
                "against the input); libdraco chose difference over a requested mesh prediction %d times\n",
                g_tally.cases, g_tally.edgebreaker, g_tally.identical, g_tally.libdraco_rejects,
                g_tally.difference_fallbacks);
    std::printf("  largest case: %s, %zu faces\n", g_tally.largest.c_str(), g_tally.largest_faces);
}

// Plain 32-bit indices need 2^21 points or more; a hand-made stream with a
// zero-cost rANS alphabet for the positions keeps that small. libdraco
// wants at most 3 points per face, hence the many faces.
void test_u32_indices(void **) {
    const uint32_t points = 1u << 21, faces = points / 3 + 1;
    std::vector<uint8_t> s = {'D', 'R', 'A', 'C', 'O', 2, 2, 1, 0, 0, 0};
    auto varint = [&s](uint32_t v) {
        for (;; v >>= 7) {
            s.push_back(static_cast<uint8_t>((v & 0x7F) | (v >= 0x80 ? 0x80 : 0)));
            if (v < 0x80) break;
        }
    };
    varint(faces);
    varint(points);
    s.push_back(1);  // plain indices
    for (uint32_t i = 0; i < 3 * faces; ++i) {
        const uint32_t idx = (i * 2654435761u) % points;
        for (int b = 0; b < 4; ++b) s.push_back(static_cast<uint8_t>(idx >> (8 * b)));
    }
    const uint8_t attr[] = {1, 1, 0, 9, 3, 0, 0, 2,  // one POSITION float32 x3, quantized
                            0xFE,                    // prediction none
                            1, 1, 1,                 // compressed, raw rANS, max bit length 1
                            1, 1, 64,                // one symbol, probability 4096
                            1, 0};                   // one byte of rANS data: state 0
    s.insert(s.end(), attr, attr + sizeof attr);
    const float grid[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const uint8_t *g = reinterpret_cast<const uint8_t *>(grid);
    s.insert(s.end(), g, g + sizeof grid);
    s.push_back(8);
    const Decoded d = decode_ours(s);
    assert_int_equal(d.error, SRM_OK);
    assert_int_equal(d.mesh.info.num_points, points);
    assert_int_equal(d.mesh.indices[5], (5 * 2654435761u) % points);
    const srm::DracoReference ref = srm::decode_draco_reference(s);
    assert_int_equal(ref.indices.size(), 3 * static_cast<size_t>(faces));
    assert_memory_equal(ref.indices.data(), d.mesh.indices, 12 * static_cast<size_t>(faces));
    assert_memory_equal(ref.grid.data(), d.mesh.positions, 12 * static_cast<size_t>(points));
}

// ---- outside the profile -----------------------------------------------------

void test_out_of_profile_streams(void **) {
    const std::vector<srm::Mesh> meshes = {srm::make_icosphere(2), srm::make_torus(20, 10, 1.0f, 0.3f)};
    for (const srm::Mesh &m : meshes) {
        auto dm = fixtures::to_draco_mesh(m, false);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_EDGEBREAKER_ENCODING, 11)).error, SRM_OK);
        // Edgebreaker streams outside the profile keep their errors.
        {
            std::vector<uint8_t> s = fixtures::libdraco_encode(*dm, draco::MESH_EDGEBREAKER_ENCODING, 11);
            s[11] = 1;  // the deprecated predictive traversal
            assert_int_equal(decode_ours(s).error, SRM_E_DRACO_METHOD);
        }
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_EDGEBREAKER_ENCODING, 0)).error, SRM_E_DRACO_ATTRIBUTE_CODING);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_EDGEBREAKER_ENCODING, 7)).error, SRM_E_DRACO_QUANTIZATION);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*fixtures::to_draco_mesh(m, true), draco::MESH_EDGEBREAKER_ENCODING, 11)).error,
                         SRM_E_DRACO_ATTRIBUTES);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, 11, true)).error, SRM_E_DRACO_GEOMETRY);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, 0)).error, SRM_E_DRACO_ATTRIBUTE_CODING);
        // (Above 21 bits libdraco's encoder needs gigabytes for its tables.)
        for (int bits : {1, 4, 7, 21})
            assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, bits)).error, SRM_E_DRACO_QUANTIZATION);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*fixtures::to_draco_mesh(m, true), draco::MESH_SEQUENTIAL_ENCODING, 11)).error,
                         SRM_E_DRACO_ATTRIBUTES);
        auto md = std::make_unique<draco::GeometryMetadata>();
        md->AddEntryInt("answer", 42);
        dm->AddMetadata(std::move(md));
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, 11)).error, SRM_E_DRACO_METADATA);
        assert_int_equal(decode_ours(fixtures::libdraco_encode(*dm, draco::MESH_EDGEBREAKER_ENCODING, 11)).error, SRM_E_DRACO_METADATA);
        // Older and newer versions, patched into a valid stream.
        std::vector<uint8_t> s = srm::encode_draco(m, O());
        for (auto v : {std::make_pair(1, 3), std::make_pair(2, 0), std::make_pair(2, 1), std::make_pair(2, 3), std::make_pair(3, 0)}) {
            s[5] = static_cast<uint8_t>(v.first);
            s[6] = static_cast<uint8_t>(v.second);
            assert_int_equal(decode_ours(s).error, SRM_E_DRACO_VERSION);
        }
    }
}

// ---- glTF through our own tinygltf --------------------------------------------

void test_gltf_write_then_read(void **) {
    const srm::Mesh torus = srm::make_torus(16, 8, 2.0f, 0.5f);
    const std::string path = "build/test-roundtrip.glb";
    srm::save_mesh(path, torus);
    const srm::Mesh back = srm::load_mesh(path);
    assert_int_equal(back.positions.size(), torus.positions.size());
    assert_memory_equal(back.positions.data(), torus.positions.data(), torus.positions.size() * 4);
    assert_memory_equal(back.indices.data(), torus.indices.data(), torus.indices.size() * 4);
    std::remove(path.c_str());
}

void test_shared_gltf_files(void **) {
    // skip() longjmps past destructors: decide before any std::string exists.
    if (std::FILE *f = std::fopen("../shared/meshes/Box.glb", "rb")) std::fclose(f);
    else skip();
    const std::string box = std::string(kMeshDir) + "/Box.glb", draco_box = std::string(kMeshDir) + "/Box_Draco.glb";
    const srm::Mesh a = srm::weld(srm::load_mesh(box)), b = srm::weld(srm::load_mesh(draco_box));
    assert_int_equal(a.num_vertices(), 8);
    assert_int_equal(a.num_faces(), 12);
    assert_int_equal(b.num_faces(), 12);
    // The Draco copy was quantized: same corners within a small tolerance.
    for (size_t i = 0; i < a.num_vertices(); ++i) {
        double best = 1e9;
        for (size_t j = 0; j < b.num_vertices(); ++j) {
            double d = 0;
            for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(double(a.positions[3 * i + c]) - b.positions[3 * j + c]));
            best = std::min(best, d);
        }
        assert_true(best < 1e-3);
    }
    const srm::Mesh duck = srm::load_mesh(std::string(kMeshDir) + "/Duck.glb");
    assert_int_equal(duck.num_vertices(), 2399);
    assert_int_equal(duck.num_faces(), 4212);
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);  // e.g. "test_u32*"
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_generated_meshes),
        cmocka_unit_test(test_shared_meshes),
        cmocka_unit_test(test_every_coding_was_exercised),
        cmocka_unit_test(test_u32_indices),
        cmocka_unit_test(test_out_of_profile_streams),
        cmocka_unit_test(test_gltf_write_then_read),
        cmocka_unit_test(test_shared_gltf_files),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
