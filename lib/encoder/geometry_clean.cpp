// geometry_clean.cpp - making a mesh what the later stages assume: welded,
// without degenerate or repeated faces, edge- and vertex-manifold, and
// consistently oriented.
#include <algorithm>
#include <array>
#include <string>

#include "geometry_internal.hpp"
#include "meshoptimizer.h"

namespace srm {

namespace {

const uint32_t kUnset = UINT32_MAX;

bool zero_area(const float *p, uint32_t a, uint32_t b, uint32_t c) {
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) {
        u[k] = static_cast<double>(p[3 * b + k]) - p[3 * a + k];
        v[k] = static_cast<double>(p[3 * c + k]) - p[3 * a + k];
    }
    // Differences and products of floats are exact in double, so exactly
    // collinear corners give exactly zero here.
    return u[1] * v[2] - u[2] * v[1] == 0 && u[2] * v[0] - u[0] * v[2] == 0 && u[0] * v[1] - u[1] * v[0] == 0;
}

// Keeps the first of each set of faces with the same three vertices.
size_t drop_duplicates(std::vector<uint32_t> &idx, std::vector<uint32_t> &input_face) {
    const size_t nf = idx.size() / 3;
    std::vector<std::array<uint32_t, 4>> keys(nf);  // sorted vertices, face
    for (uint32_t f = 0; f < nf; ++f) {
        keys[f] = {idx[3 * f], idx[3 * f + 1], idx[3 * f + 2], f};
        std::sort(keys[f].begin(), keys[f].begin() + 3);
    }
    std::sort(keys.begin(), keys.end());
    std::vector<uint8_t> drop(nf, 0);
    for (size_t i = 1; i < nf; ++i)
        if (std::equal(keys[i].begin(), keys[i].begin() + 3, keys[i - 1].begin())) drop[keys[i][3]] = 1;
    size_t out = 0;
    for (size_t f = 0; f < nf; ++f) {
        if (drop[f]) continue;
        std::copy(&idx[3 * f], &idx[3 * f] + 3, &idx[3 * out]);
        input_face[out++] = input_face[f];
    }
    idx.resize(3 * out);
    input_face.resize(out);
    return nf - out;
}

void refuse_nonmanifold_edges(const std::vector<geom::Side> &sides, const std::vector<uint32_t> &first_input) {
    size_t count = 0, example = 0, example_faces = 0;
    for (size_t i = 0; i < sides.size();) {
        size_t j = i + 1;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        if (j - i > 2 && count++ == 0) {
            example = i;
            example_faces = j - i;
        }
        i = j;
    }
    if (count == 0) return;
    const uint32_t a = first_input[sides[example].key >> 32], b = first_input[sides[example].key & 0xFFFFFFFFu];
    throw Error("clean: " + std::to_string(count) + " non-manifold edge" + (count == 1 ? "" : "s") +
                " (used by more than two faces), e.g. between vertices " + std::to_string(a) + " and " +
                std::to_string(b) + " (" + std::to_string(example_faces) + " faces)");
}

// Breadth-first over faces that share an edge; each face's flip makes it
// traverse every shared edge opposite to its neighbour. Returns the flips.
std::vector<uint8_t> orientation(const std::vector<uint32_t> &idx, const std::vector<geom::Side> &sides,
                                 const std::vector<uint32_t> &input_face) {
    std::vector<uint32_t> across(idx.size(), kUnset);  // the other corner of the edge of a side
    for (size_t i = 0; i + 1 < sides.size(); ++i)
        if (sides[i].key == sides[i + 1].key) {
            across[sides[i].corner] = sides[i + 1].corner;
            across[sides[i + 1].corner] = sides[i].corner;
        }
    const size_t nf = idx.size() / 3;
    std::vector<uint8_t> flip(nf, 0), seen(nf, 0);
    std::vector<uint32_t> queue;
    size_t one_sided = 0;
    uint32_t example = 0;
    for (uint32_t seed = 0; seed < nf; ++seed) {
        if (seen[seed]) continue;
        seen[seed] = 1;
        queue.assign(1, seed);
        bool consistent = true;
        for (size_t q = 0; q < queue.size(); ++q) {
            const uint32_t f = queue[q];
            for (uint32_t c = 3 * f; c < 3 * f + 3; ++c) {
                const uint32_t o = across[c];
                if (o == kUnset) continue;
                const uint32_t g = o / 3;
                const uint8_t want = flip[f] ^ (geom::forward(idx, c) == geom::forward(idx, o));
                if (!seen[g]) {
                    seen[g] = 1;
                    flip[g] = want;
                    queue.push_back(g);
                } else if (flip[g] != want) {
                    consistent = false;
                }
            }
        }
        if (!consistent && one_sided++ == 0) example = input_face[seed];
    }
    if (one_sided)
        throw Error("clean: " + std::to_string(one_sided) + " connected component" + (one_sided == 1 ? " is" : "s are") +
                    " one-sided (like a Moebius strip) and cannot be oriented, e.g. the one with face " +
                    std::to_string(example));
    return flip;
}

}  // namespace

Mesh clean(const Mesh &m, CleanReport *report) {
    geom::check_mesh(m, "clean");
    CleanReport r;
    const size_t nv = m.num_vertices();

    // Welding keeps the order of first occurrence, so vertex order survives.
    std::vector<unsigned int> remap(nv);
    const size_t nw =
        nv ? meshopt_generateVertexRemap(remap.data(), nullptr, nv, m.positions.data(), nv, 3 * sizeof(float)) : 0;
    r.welded_vertices = nv - nw;
    std::vector<float> pos(3 * nw);
    if (nv) meshopt_remapVertexBuffer(pos.data(), m.positions.data(), nv, 3 * sizeof(float), remap.data());
    std::vector<uint32_t> first_input(nw, kUnset);  // for messages in the caller's numbering
    for (uint32_t i = 0; i < nv; ++i)
        if (first_input[remap[i]] == kUnset) first_input[remap[i]] = i;

    std::vector<uint32_t> idx, input_face;
    idx.reserve(m.indices.size());
    input_face.reserve(m.num_faces());
    for (uint32_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t a = remap[m.indices[3 * f]], b = remap[m.indices[3 * f + 1]], c = remap[m.indices[3 * f + 2]];
        if (a == b || b == c || a == c || zero_area(pos.data(), a, b, c)) {
            ++r.degenerate_faces;
            continue;
        }
        idx.insert(idx.end(), {a, b, c});
        input_face.push_back(f);
    }
    r.duplicate_faces = drop_duplicates(idx, input_face);

    {
        const std::vector<geom::Side> sides = geom::sorted_sides(idx);
        refuse_nonmanifold_edges(sides, first_input);
        const std::vector<uint8_t> flip = orientation(idx, sides, input_face);
        for (size_t f = 0; f < flip.size(); ++f)
            if (flip[f]) {
                std::swap(idx[3 * f + 1], idx[3 * f + 2]);
                ++r.flipped_faces;
            }
    }

    // Fans after flipping: flips move vertices between corners.
    std::vector<uint32_t> corner_vertex, copied_from;
    {
        geom::UnionFind fans = geom::corner_fans(idx, geom::sorted_sides(idx));
        r.split_vertices = geom::split_fans(idx, fans, nw, &corner_vertex, &copied_from);
    }
    // Reserved first, so that no push_back reallocates under the element it copies.
    pos.reserve(pos.size() + 3 * copied_from.size());
    for (uint32_t v : copied_from)
        for (int k = 0; k < 3; ++k) pos.push_back(pos[3 * v + k]);

    const size_t total = nw + copied_from.size();
    std::vector<uint32_t> renumber(total, kUnset);
    for (uint32_t v : corner_vertex) renumber[v] = 0;
    Mesh out;
    uint32_t next = 0;
    for (size_t v = 0; v < total; ++v) {
        if (renumber[v] == kUnset) continue;
        renumber[v] = next++;
        out.positions.insert(out.positions.end(), &pos[3 * v], &pos[3 * v] + 3);
    }
    r.unused_vertices = total - next;
    out.indices.resize(corner_vertex.size());
    for (size_t c = 0; c < corner_vertex.size(); ++c) out.indices[c] = renumber[corner_vertex[c]];
    if (report) *report = r;
    return out;
}

}  // namespace srm
