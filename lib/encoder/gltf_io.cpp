// gltf_io.cpp - glTF 2.0 and GLB through tinygltf, compiled here.
//
// Debian's libdraco.so carries an old copy of tinygltf's symbols; linking
// libtinygltf.so next to it breaks glTF loading. So we compile tinygltf's
// implementation into this file and never link libtinygltf (the glTF
// write-then-read test guards this). tinygltf decodes KHR_draco_mesh_compression
// primitives itself, through libdraco, into ordinary accessors.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_ENABLE_DRACO  // KHR_draco_mesh_compression, decoded by libdraco
#include <tiny_gltf.h>

#include <array>
#include <cstring>
#include <sstream>

#include "mesh_internal.hpp"

namespace srm {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF stores it

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4 &a, const Mat4 &b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int row = 0; row < 4; ++row) {
            double s = 0;
            for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
            r[c * 4 + row] = s;
        }
    return r;
}

Mat4 local_matrix(const tinygltf::Node &n) {
    if (n.matrix.size() == 16) {
        Mat4 m;
        std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
        return m;
    }
    Mat4 t = identity(), r = identity(), s = identity();
    if (n.translation.size() == 3) { t[12] = n.translation[0]; t[13] = n.translation[1]; t[14] = n.translation[2]; }
    if (n.rotation.size() == 4) {
        const double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
        r = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
             2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
             2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
             0, 0, 0, 1};
    }
    if (n.scale.size() == 3) { s[0] = n.scale[0]; s[5] = n.scale[1]; s[10] = n.scale[2]; }
    return mul(t, mul(r, s));
}

struct Loader {
    const tinygltf::Model &model;
    const std::string &path;
    Mesh out;
    int skipped_primitives = 0;

    [[noreturn]] void fail(const std::string &msg) const { file_error(ErrorCode::malformed_file, path, "glTF: " + msg); }

    // Start of element i of an accessor, bounds-checked against its view.
    const uint8_t *element(const tinygltf::Accessor &a, size_t i, size_t &component_size) const {
        if (a.sparse.isSparse) fail("sparse accessors are not supported");
        if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
            fail("an accessor has no buffer view");
        const tinygltf::BufferView &v = model.bufferViews[a.bufferView];
        const tinygltf::Buffer &b = model.buffers.at(v.buffer);
        component_size = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(a.componentType));
        const size_t ncomp = static_cast<size_t>(tinygltf::GetNumComponentsInType(a.type));
        const size_t stride = v.byteStride ? v.byteStride : component_size * ncomp;
        const size_t off = v.byteOffset + a.byteOffset + i * stride;
        if (off + component_size * ncomp > b.data.size() || off + component_size * ncomp > v.byteOffset + v.byteLength)
            fail("an accessor reads past its buffer");
        return b.data.data() + off;
    }

    // Component c of element i as double (normalized integers scaled as
    // glTF defines).
    double read(const tinygltf::Accessor &a, size_t i, int c) const {
        size_t cs;
        const uint8_t *p = element(a, i, cs) + cs * static_cast<size_t>(c);
        switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
        case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return a.normalized ? std::max(v / 127.0, -1.0) : v; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return a.normalized ? p[0] / 255.0 : p[0];
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return a.normalized ? std::max(v / 32767.0, -1.0) : v; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return a.normalized ? v / 65535.0 : v; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
        default: fail("an accessor has an unknown component type");
        }
    }

    void add_triangles(std::vector<float> pos, const std::vector<uint32_t> &idx, int mode, const Mat4 &m) {
        const uint32_t base = static_cast<uint32_t>(out.num_vertices());
        const size_t n = pos.size() / 3;
        for (size_t i = 0; i < n; ++i) {
            const double x = pos[3 * i], y = pos[3 * i + 1], z = pos[3 * i + 2];
            for (int r = 0; r < 3; ++r)
                out.positions.push_back(static_cast<float>(m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r]));
        }
        for (uint32_t i : idx)
            if (i >= n) fail("a primitive index is out of range");
        auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
            out.indices.insert(out.indices.end(), {base + a, base + b, base + c});
        };
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            for (size_t i = 0; i + 2 < idx.size(); i += 3) tri(idx[i], idx[i + 1], idx[i + 2]);
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (size_t i = 0; i + 2 < idx.size(); ++i)
                (i & 1) ? tri(idx[i + 1], idx[i], idx[i + 2]) : tri(idx[i], idx[i + 1], idx[i + 2]);
        } else {  // fan
            for (size_t i = 1; i + 1 < idx.size(); ++i) tri(idx[0], idx[i], idx[i + 1]);
        }
    }

    void add_mesh(const tinygltf::Mesh &mesh, const Mat4 &m) {
        for (const tinygltf::Primitive &p : mesh.primitives) {
            const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
            if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                ++skipped_primitives;
                continue;
            }
            auto it = p.attributes.find("POSITION");
            if (it == p.attributes.end()) fail("a primitive has no POSITION attribute");
            const tinygltf::Accessor &pa = model.accessors.at(it->second);
            if (pa.type != TINYGLTF_TYPE_VEC3) fail("POSITION is not a 3-vector");
            std::vector<float> pos(3 * pa.count);
            for (size_t i = 0; i < pa.count; ++i)
                for (int c = 0; c < 3; ++c) pos[3 * i + c] = static_cast<float>(read(pa, i, c));
            std::vector<uint32_t> idx;
            if (p.indices >= 0) {
                const tinygltf::Accessor &ia = model.accessors.at(p.indices);
                if (ia.type != TINYGLTF_TYPE_SCALAR) fail("indices are not scalars");
                idx.resize(ia.count);
                for (size_t i = 0; i < ia.count; ++i) idx[i] = static_cast<uint32_t>(read(ia, i, 0));
            } else {
                idx.resize(pa.count);
                for (size_t i = 0; i < pa.count; ++i) idx[i] = static_cast<uint32_t>(i);
            }
            add_triangles(std::move(pos), idx, mode, m);
        }
    }

    void add_node(int index, const Mat4 &parent, int depth) {
        if (index < 0 || index >= static_cast<int>(model.nodes.size())) fail("a node index is out of range");
        if (depth > 256) fail("the node hierarchy is too deep (a cycle?)");
        const tinygltf::Node &n = model.nodes[index];
        const Mat4 m = mul(parent, local_matrix(n));
        if (n.mesh >= 0) add_mesh(model.meshes.at(n.mesh), m);
        for (int c : n.children) add_node(c, m, depth + 1);
    }
};

bool ignore_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
                  const unsigned char *, int, void *) {
    return true;  // only geometry matters here; textures are kept undecoded
}

}  // namespace

Mesh load_gltf(const std::string &path) {
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(ignore_image, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = lower_extension(path) == "glb" ? gltf.LoadBinaryFromFile(&model, &err, &warn, path)
                                                   : gltf.LoadASCIIFromFile(&model, &err, &warn, path);
    if (!ok) file_error(ErrorCode::malformed_file, path, "cannot read glTF: " + (err.empty() ? warn : err));
    Loader l{model, path, {}};
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size()) ? model.defaultScene : 0;
        for (int n : model.scenes[s].nodes) l.add_node(n, identity(), 0);
    } else {
        for (const tinygltf::Mesh &m : model.meshes) l.add_mesh(m, identity());
    }
    return l.out;
}

std::vector<uint8_t> glb_bytes(const Mesh &mesh) {
    tinygltf::Model model;
    tinygltf::Buffer buffer;
    const size_t pos_bytes = mesh.positions.size() * sizeof(float);
    const size_t idx_bytes = mesh.indices.size() * sizeof(uint32_t);
    buffer.data.resize(pos_bytes + idx_bytes);
    std::memcpy(buffer.data.data(), mesh.positions.data(), pos_bytes);
    std::memcpy(buffer.data.data() + pos_bytes, mesh.indices.data(), idx_bytes);
    model.buffers.push_back(buffer);

    tinygltf::BufferView pv, iv;
    pv.buffer = 0; pv.byteOffset = 0; pv.byteLength = pos_bytes; pv.target = TINYGLTF_TARGET_ARRAY_BUFFER;
    iv.buffer = 0; iv.byteOffset = pos_bytes; iv.byteLength = idx_bytes; iv.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    model.bufferViews = {pv, iv};

    tinygltf::Accessor pa, ia;
    pa.bufferView = 0; pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT; pa.count = mesh.num_vertices(); pa.type = TINYGLTF_TYPE_VEC3;
    std::vector<double> lo(3, 0.0), hi(3, 0.0);
    for (size_t i = 0; i < mesh.num_vertices(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = mesh.positions[3 * i + c];
            if (i == 0 || v < lo[c]) lo[c] = v;
            if (i == 0 || v > hi[c]) hi[c] = v;
        }
    pa.minValues = lo; pa.maxValues = hi;  // required for POSITION
    ia.bufferView = 1; ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT; ia.count = mesh.indices.size(); ia.type = TINYGLTF_TYPE_SCALAR;
    model.accessors = {pa, ia};

    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = 0;
    prim.indices = 1;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh m;
    m.primitives.push_back(prim);
    model.meshes.push_back(m);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    model.scenes.push_back(scene);
    model.defaultScene = 0;
    model.asset.version = "2.0";
    model.asset.generator = "srmesh";

    tinygltf::TinyGLTF gltf;
    std::ostringstream out;
    if (!gltf.WriteGltfSceneToStream(&model, out, false, true)) throw Error("tinygltf cannot make a GLB of the mesh");
    const std::string s = out.str();
    return std::vector<uint8_t>(s.begin(), s.end());
}

}  // namespace srm
