// srmesh_encoder.hpp - the host side of srmesh (C++17).
//
// Loads ordinary meshes, cleans and simplifies them, and writes the Draco
// base-mesh profile with libdraco. The embedded decoder is srmesh.h; this
// part links Draco, tinygltf and meshoptimizer and is not meant for devices.
//
// Errors are reported by throwing srm::Error with a message meant for people.
#ifndef SRMESH_ENCODER_HPP
#define SRMESH_ENCODER_HPP

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace srm {

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A triangle mesh: xyz positions and three vertex indices per face.
struct Mesh {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    size_t num_vertices() const { return positions.size() / 3; }
    size_t num_faces() const { return indices.size() / 3; }
};

// ---- files ---------------------------------------------------------------

// Reads OBJ, PLY, STL (through Draco's readers), OFF, Hoppe's .m, and glTF or
// GLB (every triangle primitive of the default scene, node transforms
// applied; KHR_draco_mesh_compression primitives decoded with libdraco).
// Polygons are split into triangle fans. The format comes from the extension.
Mesh load_mesh(const std::string &path);

// Writes OBJ, PLY (binary little-endian) or GLB, chosen by the extension.
void save_mesh(const std::string &path, const Mesh &mesh);

// ---- generated meshes (for tests and for the demo) -----------------------

// Icosahedron split 1-to-4 `levels` times, projected on the unit sphere.
Mesh make_icosphere(int levels);
// Torus around the z axis: major radius R, minor radius r.
Mesh make_torus(int major_segments, int minor_segments, float R, float r);
// Random positions in [-1, 1]^3 and random faces of distinct vertices; not a
// manifold, only a stress test for coders.
Mesh make_random_mesh(uint32_t num_vertices, uint32_t num_faces, uint32_t seed);

// ---- cleaning (meshoptimizer) --------------------------------------------

// Merges vertices with bit-identical positions, drops faces that use a vertex
// twice and vertices no face uses.
Mesh weld(const Mesh &mesh);
// Simplifies towards target_faces faces, keeping open borders in place; it
// may stop above the target where borders or topology block collapses. The
// result is welded and compact.
Mesh simplify(const Mesh &mesh, size_t target_faces);

// ---- Draco base mesh ------------------------------------------------------

// Every libdraco option that shapes the stream, set explicitly so the result
// stays inside the profile whatever libdraco's defaults are.
struct DracoOptions {
    int quantization_bits = 14;       // 8..20 in the profile
    bool compress_connectivity = true;  // entropy-coded index differences
    bool predict_positions = true;    // difference prediction (else none)
    bool entropy_code_positions = true; // rANS-coded values (else plain)
    int speed = 5;                    // libdraco speed 0..10 (affects rANS precision)
};

// Encodes with MESH_SEQUENTIAL_ENCODING: faces and vertices keep their order.
std::vector<uint8_t> encode_draco(const Mesh &mesh, const DracoOptions &opts);

// Decoded by libdraco (for comparison with the C99 decoder): faces, integer
// grid positions (the attribute transform skipped) and dequantized floats.
struct DracoReference {
    std::vector<uint32_t> indices;
    std::vector<int32_t> grid;
    std::vector<float> positions;
};
DracoReference decode_draco_reference(const std::vector<uint8_t> &stream);

// ---- bytes ------------------------------------------------------------------

std::vector<uint8_t> read_file(const std::string &path);
void write_file(const std::string &path, const std::vector<uint8_t> &bytes);

}  // namespace srm

#endif  // SRMESH_ENCODER_HPP
