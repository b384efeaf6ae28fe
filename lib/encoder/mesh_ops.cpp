// mesh_ops.cpp - generated meshes, welding and simplification.
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "meshoptimizer.h"
#include "mesh_internal.hpp"

namespace srm {

Mesh make_icosphere(int levels) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    Mesh m;
    m.positions = {-1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t,
                   0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1};
    m.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const uint32_t v = static_cast<uint32_t>(m.num_vertices());
            for (int c = 0; c < 3; ++c) m.positions.push_back((m.positions[3 * a + c] + m.positions[3 * b + c]) / 2);
            mid[key] = v;
            return v;
        };
        std::vector<uint32_t> next;
        for (size_t f = 0; f < m.num_faces(); ++f) {
            const uint32_t a = m.indices[3 * f], b = m.indices[3 * f + 1], c = m.indices[3 * f + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        m.indices.swap(next);
    }
    for (size_t i = 0; i < m.num_vertices(); ++i) {
        float *p = &m.positions[3 * i];
        const float len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (int c = 0; c < 3; ++c) p[c] /= len;
    }
    return m;
}

Mesh make_torus(int major_segments, int minor_segments, float R, float r) {
    if (major_segments < 3 || minor_segments < 3) throw Error("a torus needs at least 3 segments each way");
    Mesh m;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < major_segments; ++i)
        for (int j = 0; j < minor_segments; ++j) {
            const double u = 2 * pi * i / major_segments, v = 2 * pi * j / minor_segments;
            m.positions.push_back(static_cast<float>((R + r * std::cos(v)) * std::cos(u)));
            m.positions.push_back(static_cast<float>((R + r * std::cos(v)) * std::sin(u)));
            m.positions.push_back(static_cast<float>(r * std::sin(v)));
        }
    auto at = [&](int i, int j) {
        return static_cast<uint32_t>((i % major_segments) * minor_segments + (j % minor_segments));
    };
    for (int i = 0; i < major_segments; ++i)
        for (int j = 0; j < minor_segments; ++j) {
            m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

Mesh make_bumpy_sphere(int levels, float amplitude) {
    Mesh m = make_icosphere(levels);
    for (size_t i = 0; i < m.num_vertices(); ++i) {
        float *p = &m.positions[3 * i];
        const float r = 1.0f + amplitude * std::sin(5 * p[0]) * std::sin(4 * p[1]) * std::sin(3 * p[2]);
        for (int c = 0; c < 3; ++c) p[c] *= r;
    }
    return m;
}

Mesh make_height_field(int n) {
    if (n < 1) throw Error("a height field needs at least one quad");
    Mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = -1.0f + 2.0f * i / n, y = -1.0f + 2.0f * j / n;
            m.positions.insert(m.positions.end(), {x, y, 0.2f * std::sin(3 * x) * std::cos(2 * y)});
        }
    auto at = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.indices.insert(m.indices.end(), {at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

Mesh make_box(int n, float bulge) {
    if (n < 1) throw Error("a box needs at least one quad a side");
    Mesh m;
    std::map<std::array<int, 3>, uint32_t> index;  // integer grid point -> vertex (sides share edges)
    auto vertex = [&](std::array<int, 3> g) {
        const auto it = index.find(g);
        if (it != index.end()) return it->second;
        float p[3];
        for (int a = 0; a < 3; ++a) p[a] = -1.0f + 2.0f * float(g[a]) / float(n);
        for (int a = 0; a < 3; ++a)
            if (g[a] == 0 || g[a] == n) {  // on a side: out along its normal
                const float u = p[(a + 1) % 3], v = p[(a + 2) % 3];
                p[a] += (g[a] == n ? 1.0f : -1.0f) * bulge * (1 - u * u) * (1 - v * v);
                break;
            }
        const uint32_t id = uint32_t(m.positions.size() / 3);
        m.positions.insert(m.positions.end(), p, p + 3);
        index[g] = id;
        return id;
    };
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    // Axes b, c of the side so that (b, c, a) is right-handed; the
                    // low side runs them the other way round.
                    const int b = (a + 1) % 3, c = (a + 2) % 3;
                    auto at = [&](int di, int dj) {
                        std::array<int, 3> g;
                        g[a] = side ? n : 0;
                        g[b] = i + di;
                        g[c] = j + dj;
                        return vertex(g);
                    };
                    const uint32_t q[4] = {at(0, 0), at(1, 0), at(1, 1), at(0, 1)};
                    if (side)
                        m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
                    else
                        m.indices.insert(m.indices.end(), {q[0], q[2], q[1], q[0], q[3], q[2]});
                }
    return m;
}

Mesh make_random_mesh(uint32_t num_vertices, uint32_t num_faces, uint32_t seed) {
    if (num_vertices < 3) throw Error("a random mesh needs at least 3 vertices");
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
    std::uniform_int_distribution<uint32_t> vertex(0, num_vertices - 1);
    Mesh m;
    for (uint32_t i = 0; i < 3 * num_vertices; ++i) m.positions.push_back(coord(rng));
    for (uint32_t f = 0; f < num_faces; ++f) {
        uint32_t a = vertex(rng), b, c;
        do b = vertex(rng); while (b == a);
        do c = vertex(rng); while (c == a || c == b);
        m.indices.insert(m.indices.end(), {a, b, c});
    }
    return m;
}

Mesh weld(const Mesh &mesh) {
    std::vector<unsigned int> remap(mesh.num_vertices());
    const size_t n = meshopt_generateVertexRemap(remap.data(), mesh.indices.data(), mesh.indices.size(),
                                                 mesh.positions.data(), mesh.num_vertices(), 3 * sizeof(float));
    Mesh out;
    out.positions.resize(3 * n);
    meshopt_remapVertexBuffer(out.positions.data(), mesh.positions.data(), mesh.num_vertices(), 3 * sizeof(float), remap.data());
    std::vector<unsigned int> idx(mesh.indices.size());
    meshopt_remapIndexBuffer(idx.data(), mesh.indices.data(), mesh.indices.size(), remap.data());
    for (size_t f = 0; f + 2 < idx.size(); f += 3)
        if (idx[f] != idx[f + 1] && idx[f + 1] != idx[f + 2] && idx[f] != idx[f + 2])
            out.indices.insert(out.indices.end(), {idx[f], idx[f + 1], idx[f + 2]});
    return out;
}

Mesh simplify(const Mesh &mesh, size_t target_faces) {
    Mesh w = weld(mesh);
    if (target_faces >= w.num_faces()) return w;  // nothing to remove
    std::vector<unsigned int> idx(w.indices.size());
    float error = 0;
    // target_error 1 (the whole extent) lets meshoptimizer go as far as the
    // count asks; LockBorder keeps open boundaries where they are.
    const size_t n = meshopt_simplify(idx.data(), w.indices.data(), w.indices.size(), w.positions.data(),
                                      w.num_vertices(), 3 * sizeof(float), 3 * target_faces, 1.0f,
                                      meshopt_SimplifyLockBorder, &error);
    idx.resize(n);
    Mesh out;
    out.positions.resize(w.positions.size());
    const size_t nv = meshopt_optimizeVertexFetch(out.positions.data(), idx.data(), idx.size(), w.positions.data(),
                                                  w.num_vertices(), 3 * sizeof(float));
    out.positions.resize(3 * nv);
    out.indices.assign(idx.begin(), idx.end());
    return out;
}

}  // namespace srm
