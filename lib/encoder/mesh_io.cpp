// mesh_io.cpp - reading and writing mesh files (OBJ, PLY, STL, OFF, .m).
// glTF and GLB live in gltf_io.cpp.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "draco/io/mesh_io.h"
#include "draco/mesh/mesh.h"
#include "mesh_internal.hpp"

namespace srm {

std::vector<uint8_t> read_file(const std::string &path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("cannot open '" + path + "' for reading");
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (f.bad()) throw Error("error while reading '" + path + "'");
    return bytes;
}

void write_file(const std::string &path, const std::vector<uint8_t> &bytes) {
    std::ofstream f(path, std::ios::binary);
    if (!f) throw Error("cannot open '" + path + "' for writing");
    f.write(reinterpret_cast<const char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!f) throw Error("error while writing '" + path + "'");
}

std::string lower_extension(const std::string &path) {
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of("/\\");
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

void add_polygon(Mesh &m, const std::vector<uint32_t> &poly, const std::string &where) {
    if (poly.size() < 3) throw Error(where + ": a face has fewer than 3 vertices");
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
        m.indices.push_back(poly[0]);
        m.indices.push_back(poly[k]);
        m.indices.push_back(poly[k + 1]);
    }
}

void check_indices(const Mesh &m, const std::string &where) {
    const size_t n = m.num_vertices();
    for (uint32_t i : m.indices)
        if (i >= n) throw Error(where + ": face index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " vertices)");
}

Mesh from_draco_mesh(const draco::Mesh &dm, const std::string &where) {
    const draco::PointAttribute *pos = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!pos) throw Error(where + ": no POSITION attribute");
    // Vertices are the position values, not Draco's points: a point is a
    // position plus, say, a texture coordinate, and faces that share a
    // position must share the vertex.
    Mesh m;
    m.positions.resize(3 * static_cast<size_t>(pos->size()));
    for (draco::AttributeValueIndex v(0); v < static_cast<uint32_t>(pos->size()); ++v)
        if (!pos->ConvertValue<float>(v, 3, &m.positions[3 * v.value()]))
            throw Error(where + ": cannot convert positions to float");
    m.indices.reserve(3 * static_cast<size_t>(dm.num_faces()));
    for (draco::FaceIndex f(0); f < dm.num_faces(); ++f)
        for (int j = 0; j < 3; ++j) m.indices.push_back(pos->mapped_index(dm.face(f)[j]).value());
    check_indices(m, where);
    return m;
}

namespace {

// Tokenizer that skips '#' comments, for OFF.
struct Words {
    std::istream &in;
    explicit Words(std::istream &s) : in(s) {}
    bool next(std::string &w) {
        while (in >> w) {
            if (w[0] != '#') return true;
            std::string rest;
            std::getline(in, rest);
        }
        return false;
    }
};

double to_number(const std::string &w, const std::string &where) {
    char *end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end) throw Error(where + ": expected a number, found '" + w + "'");
    return v;
}

Mesh load_off(const std::string &path) {
    std::ifstream f(path);
    if (!f) throw Error("cannot open '" + path + "' for reading");
    Words words(f);
    std::string w;
    if (!words.next(w) || w.size() < 3 || w.compare(w.size() - 3, 3, "OFF") != 0)
        throw Error(path + ": not an OFF file (no OFF header)");
    if (w != "OFF") throw Error(path + ": OFF variant '" + w + "' is not supported (only plain OFF)");
    auto number = [&](const char *what) {
        if (!words.next(w)) throw Error(path + ": file ends before " + what);
        return to_number(w, path);
    };
    const double nv = number("the vertex count"), nf = number("the face count");
    number("the edge count");
    if (nv < 0 || nf < 0 || nv > 1e9 || nf > 1e9) throw Error(path + ": impossible vertex or face count");
    Mesh m;
    m.positions.resize(3 * static_cast<size_t>(nv));
    for (float &x : m.positions) x = static_cast<float>(number("all vertices are read"));
    std::vector<uint32_t> poly;
    for (size_t i = 0; i < static_cast<size_t>(nf); ++i) {
        const double k = number("all faces are read");
        if (k < 3 || k > 1e6) throw Error(path + ": a face has an impossible vertex count");
        poly.resize(static_cast<size_t>(k));
        for (uint32_t &v : poly) {
            const double x = number("all faces are read");
            if (x < 0 || x >= nv) throw Error(path + ": face index out of range");
            v = static_cast<uint32_t>(x);
        }
        add_polygon(m, poly, path);
        std::string rest;
        std::getline(f, rest);  // optional per-face colour
    }
    return m;
}

// Hoppe's .m: "Vertex id x y z {...}" and "Face id v1 v2 v3 {...}" with
// arbitrary positive ids.
Mesh load_hoppe_m(const std::string &path) {
    std::ifstream f(path);
    if (!f) throw Error("cannot open '" + path + "' for reading");
    Mesh m;
    std::vector<std::pair<long, std::vector<long>>> faces;
    std::vector<std::pair<long, size_t>> ids;  // id -> vertex
    std::string line;
    while (std::getline(f, line)) {
        std::istringstream s(line.substr(0, line.find('{')));
        std::string kind;
        if (!(s >> kind) || kind[0] == '#') continue;
        if (kind == "Vertex") {
            long id;
            float x, y, z;
            if (!(s >> id >> x >> y >> z)) throw Error(path + ": malformed Vertex line: " + line);
            ids.emplace_back(id, m.num_vertices());
            m.positions.insert(m.positions.end(), {x, y, z});
        } else if (kind == "Face") {
            long id, v;
            std::vector<long> poly;
            if (!(s >> id)) throw Error(path + ": malformed Face line: " + line);
            while (s >> v) poly.push_back(v);
            faces.emplace_back(id, poly);
        }
    }
    std::sort(ids.begin(), ids.end());
    std::vector<uint32_t> poly;
    for (const auto &face : faces) {
        poly.clear();
        for (long v : face.second) {
            auto it = std::lower_bound(ids.begin(), ids.end(), std::make_pair(v, size_t(0)));
            if (it == ids.end() || it->first != v) throw Error(path + ": face uses unknown vertex id " + std::to_string(v));
            poly.push_back(static_cast<uint32_t>(it->second));
        }
        add_polygon(m, poly, path);
    }
    return m;
}

// npm mesh modules: `exports.positions=[[x,y,z],...]` and
// `exports.cells=[[a,b,c],...]` (the convention of packages like `bunny`).
Mesh load_js_module(const std::string &path) {
    const std::vector<uint8_t> bytes = read_file(path);
    const std::string text(bytes.begin(), bytes.end());
    auto numbers = [&](const char *key) {
        const size_t at = text.find(key);
        if (at == std::string::npos) throw Error(path + ": no '" + key + "' in this module");
        size_t p = text.find('[', at);
        std::vector<double> out;
        int depth = 0;
        for (; p < text.size(); ++p) {
            const char c = text[p];
            if (c == '[') ++depth;
            else if (c == ']') {
                if (--depth == 0) break;
            } else if (c == '-' || c == '.' || (c >= '0' && c <= '9')) {
                char *end = nullptr;
                out.push_back(std::strtod(text.c_str() + p, &end));
                p = size_t(end - text.c_str()) - 1;
            }
        }
        if (depth != 0) throw Error(path + ": '" + key + "' does not close");
        return out;
    };
    const std::vector<double> pos = numbers("positions"), cells = numbers("cells");
    if (pos.size() % 3 || cells.size() % 3) throw Error(path + ": positions or cells are not triples");
    Mesh m;
    for (double v : pos) m.positions.push_back(static_cast<float>(v));
    for (double v : cells) {
        if (v < 0 || v != std::floor(v)) throw Error(path + ": a cell index is not a non-negative integer");
        m.indices.push_back(static_cast<uint32_t>(v));
    }
    return m;
}

Mesh load_with_draco(const std::string &path) {
    auto result = draco::ReadMeshFromFile(path);
    if (!result.ok()) throw Error(path + ": " + result.status().error_msg_string());
    return from_draco_mesh(*result.value(), path);
}

void save_obj(const std::string &path, const Mesh &m) {
    std::FILE *f = std::fopen(path.c_str(), "w");
    if (!f) throw Error("cannot open '" + path + "' for writing");
    for (size_t i = 0; i < m.num_vertices(); ++i)
        std::fprintf(f, "v %.9g %.9g %.9g\n", m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
    for (size_t i = 0; i < m.num_faces(); ++i)
        std::fprintf(f, "f %u %u %u\n", m.indices[3 * i] + 1, m.indices[3 * i + 1] + 1, m.indices[3 * i + 2] + 1);
    if (std::fclose(f) != 0) throw Error("error while writing '" + path + "'");
}

void save_ply(const std::string &path, const Mesh &m) {
    std::ofstream f(path, std::ios::binary);
    if (!f) throw Error("cannot open '" + path + "' for writing");
    f << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.num_vertices()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.num_faces()
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
    // The machines we build for are little-endian; PLY asks for it here.
    f.write(reinterpret_cast<const char *>(m.positions.data()), static_cast<std::streamsize>(m.positions.size() * 4));
    for (size_t i = 0; i < m.num_faces(); ++i) {
        const unsigned char three = 3;
        f.write(reinterpret_cast<const char *>(&three), 1);
        f.write(reinterpret_cast<const char *>(&m.indices[3 * i]), 12);
    }
    if (!f) throw Error("error while writing '" + path + "'");
}

}  // namespace

Mesh load_mesh(const std::string &path) {
    const std::string ext = lower_extension(path);
    if (std::FILE *f = std::fopen(path.c_str(), "rb")) std::fclose(f);
    else throw Error("cannot open '" + path + "': " + std::strerror(errno));
    Mesh m;
    if (ext == "obj" || ext == "ply" || ext == "stl") m = load_with_draco(path);
    else if (ext == "off") m = load_off(path);
    else if (ext == "m") m = load_hoppe_m(path);
    else if (ext == "gltf" || ext == "glb") m = load_gltf(path);
    else if (ext == "js") m = load_js_module(path);
    else throw Error(path + ": unknown mesh format '." + ext + "' (use obj, ply, stl, off, m, gltf, glb or js)");
    check_indices(m, path);
    if (m.num_faces() == 0) throw Error(path + ": the file holds no triangles");
    return m;
}

void save_mesh(const std::string &path, const Mesh &mesh) {
    const std::string ext = lower_extension(path);
    if (ext == "obj") save_obj(path, mesh);
    else if (ext == "ply") save_ply(path, mesh);
    else if (ext == "glb") save_glb(path, mesh);
    else throw Error(path + ": cannot write '." + ext + "' (use obj, ply or glb)");
}

}  // namespace srm
