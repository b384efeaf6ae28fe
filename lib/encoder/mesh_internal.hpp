// mesh_internal.hpp - helpers shared by the encoder's source files.
#ifndef SRMESH_MESH_INTERNAL_HPP
#define SRMESH_MESH_INTERNAL_HPP

#include <string>
#include <vector>

#include "../srmesh_encoder.hpp"

namespace draco {
class Mesh;
}

namespace srm {

std::string lower_extension(const std::string &path);
// Appends a polygon as a triangle fan.
void add_polygon(Mesh &m, const std::vector<uint32_t> &poly, const std::string &where);
void check_indices(const Mesh &m, const std::string &where);
// Positions of every point (converted to float) and faces of a Draco mesh.
Mesh from_draco_mesh(const draco::Mesh &dm, const std::string &where);

Mesh load_gltf(const std::string &path);
void save_glb(const std::string &path, const Mesh &mesh);

}  // namespace srm

#endif
