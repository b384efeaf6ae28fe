// mesh_internal.hpp - helpers shared by the encoder's source files.
#ifndef SRMESH_MESH_INTERNAL_HPP
#define SRMESH_MESH_INTERNAL_HPP

#include <string>
#include <vector>

#include "../srmesh_encoder.hpp"

namespace srm {

std::string lower_extension(const std::string &path);
// Throws Error("PATH: WHAT", code, path).
[[noreturn]] void file_error(ErrorCode code, const std::string &path, const std::string &what);
// A coordinate read as a double, as a float; malformed_file (naming `path`)
// when no float holds it (beyond +-FLT_MAX, infinite, not a number).
float to_coordinate(double v, const std::string &path);
// Appends a polygon as a triangle fan.
void add_polygon(Mesh &m, const std::vector<uint32_t> &poly, const std::string &where);
void check_indices(const Mesh &m, const std::string &where);

// The readers of load_mesh, one per format; they throw file_error.
Mesh load_ply(const std::string &path);  // ply_io.cpp
Mesh load_gltf(const std::string &path);  // gltf_io.cpp
// The GLB file's bytes (gltf_io.cpp).
std::vector<uint8_t> glb_bytes(const Mesh &mesh);

}  // namespace srm

#endif
