/* topology.c - base mesh adjacency (see topology.h). */
#include "topology.h"

static uint32_t next3(uint32_t h) { return h - h % 3 + (h % 3 + 1) % 3; }
static uint32_t prev3(uint32_t h) { return h - h % 3 + (h % 3 + 2) % 3; }

uint32_t srm_he_tail(const srm_topo *t, uint32_t h) { return t->faces[h]; }
uint32_t srm_he_head(const srm_topo *t, uint32_t h) { return t->faces[next3(h)]; }

uint32_t srm_vertex_valence(const srm_topo *t, uint32_t v)
{
    return t->ring_start[v + 1] - t->ring_start[v];
}

srm_error srm_topo_set_creases(srm_topo *t, const uint8_t *crease)
{
    uint32_t e;
    t->crease = 0;
    for (e = 0; e < t->num_edges; ++e)
        if (crease[e] > 1 || (crease[e] && t->twin[t->edge_he[e]] < 0)) return SRM_E_CORRUPT;
    for (e = 0; e < t->num_edges; ++e)
        if (crease[e]) {
            t->vflags[srm_he_tail(t, t->edge_he[e])] |= SRM_VERTEX_CREASE;
            t->vflags[srm_he_head(t, t->edge_he[e])] |= SRM_VERTEX_CREASE;
        }
    t->crease = crease;
    return SRM_OK;
}

int srm_he_cut(const srm_topo *t, uint32_t h)
{
    return t->twin[h] < 0 || (t->crease && t->crease[t->edge_of[h]]);
}

size_t srm_topo_workspace_size(uint32_t num_vertices, uint32_t num_faces)
{
    const size_t h = (size_t)num_faces * 3u;
    size_t n = srm_ws_array(h, sizeof(int32_t));              /* twin */
    n = srm_ws_add(n, srm_ws_array(h, sizeof(uint32_t)));     /* edge_of */
    n = srm_ws_add(n, srm_ws_array(h, sizeof(uint32_t)));     /* edge_he */
    n = srm_ws_add(n, srm_ws_array((size_t)num_vertices + 1, sizeof(uint32_t)));
    n = srm_ws_add(n, srm_ws_array(h + num_vertices, sizeof(int32_t)));
    n = srm_ws_add(n, srm_ws_array(num_vertices, 1));
    /* Temporary: outgoing half-edges per vertex. */
    n = srm_ws_add(n, srm_ws_array((size_t)num_vertices + 1, sizeof(uint32_t)));
    return srm_ws_add(n, srm_ws_array(h, sizeof(uint32_t)));
}

srm_error srm_topo_build(srm_topo *t, const uint32_t *faces, uint32_t num_faces,
                         uint32_t num_vertices, srm_arena *ws)
{
    const uint32_t nh = num_faces * 3u;
    uint32_t *out_start, *out_list, h, v, i, k, e = 0, total = 0;
    size_t mark;

    if (num_faces > 0xFFFFFFFFu / 3 || num_vertices >= 0x7FFFFFFFu) return SRM_E_LIMIT;
    t->num_vertices = num_vertices;
    t->num_faces = num_faces;
    t->faces = faces;
    t->crease = 0;
    t->twin = (int32_t *)srm_arena_alloc(ws, (size_t)nh * sizeof(int32_t));
    t->edge_of = (uint32_t *)srm_arena_alloc(ws, (size_t)nh * sizeof(uint32_t));
    t->edge_he = (uint32_t *)srm_arena_alloc(ws, (size_t)nh * sizeof(uint32_t));
    t->ring_start = (uint32_t *)srm_arena_alloc(ws, ((size_t)num_vertices + 1) * sizeof(uint32_t));
    t->ring = (int32_t *)srm_arena_alloc(ws, ((size_t)nh + num_vertices) * sizeof(int32_t));
    t->vflags = (uint8_t *)srm_arena_alloc(ws, num_vertices);
    mark = srm_arena_mark(ws);
    out_start = (uint32_t *)srm_arena_alloc(ws, ((size_t)num_vertices + 1) * sizeof(uint32_t));
    out_list = (uint32_t *)srm_arena_alloc(ws, (size_t)nh * sizeof(uint32_t));
    if (!t->twin || !t->edge_of || !t->edge_he || !t->ring_start || !t->ring || !t->vflags ||
        !out_start || !out_list)
        return SRM_E_WORKSPACE_TOO_SMALL;

    /* Outgoing half-edges of each vertex, in half-edge order. */
    for (v = 0; v <= num_vertices; ++v) out_start[v] = 0;
    for (h = 0; h < nh; ++h) {
        const uint32_t a = faces[h], b = faces[next3(h)];
        if (a >= num_vertices || a == b) return SRM_E_CORRUPT;
        ++out_start[a + 1];
    }
    for (v = 0; v < num_vertices; ++v) out_start[v + 1] += out_start[v];
    for (v = 0; v < num_vertices; ++v) t->ring_start[v] = out_start[v]; /* fill cursors */
    for (h = 0; h < nh; ++h) out_list[t->ring_start[faces[h]]++] = h;

    /* Twins: the half-edge b->a for every a->b; a repeated a->b means two
     * faces share an edge in the same direction (or three faces share it). */
    for (h = 0; h < nh; ++h) {
        const uint32_t a = faces[h], b = faces[next3(h)];
        int32_t twin = -1;
        for (i = out_start[a]; i < out_start[a + 1]; ++i)
            if (out_list[i] != h && faces[next3(out_list[i])] == b) return SRM_E_CORRUPT;
        for (i = out_start[b]; i < out_start[b + 1]; ++i)
            if (faces[next3(out_list[i])] == a) {
                if (twin >= 0) return SRM_E_CORRUPT;
                twin = (int32_t)out_list[i];
            }
        t->twin[h] = twin;
    }

    /* Edges, numbered by first appearance. */
    for (h = 0; h < nh; ++h)
        if (t->twin[h] < 0 || h < (uint32_t)t->twin[h]) {
            t->edge_he[e] = h;
            t->edge_of[h] = e;
            if (t->twin[h] >= 0) t->edge_of[t->twin[h]] = e;
            ++e;
        }
    t->num_edges = e;

    /* Rings: counter-clockwise around each vertex. Turning counter-clockwise
     * from out-going half-edge h (in face (v, x, y)) leads to the twin of
     * y->v. A boundary vertex starts at its out-going boundary half-edge and
     * ends with the in-coming one; an interior vertex starts at its first
     * out-going half-edge and comes back to it. */
    for (v = 0; v < num_vertices; ++v) {
        const uint32_t deg = out_start[v + 1] - out_start[v];
        uint32_t start = 0, boundary_out = 0, count = 0;
        t->ring_start[v] = total;
        t->vflags[v] = 0;
        if (deg == 0) continue; /* a vertex no face uses: no ring */
        start = out_list[out_start[v]];
        for (i = out_start[v]; i < out_start[v + 1]; ++i)
            if (t->twin[out_list[i]] < 0) {
                ++boundary_out;
                start = out_list[i];
            }
        if (boundary_out > 1) return SRM_E_CORRUPT; /* two fans meet at v */
        h = start;
        for (k = 0; k <= deg; ++k) {
            const int32_t back = t->twin[prev3(h)];
            t->ring[total + count++] = (int32_t)h;
            if (back < 0) { /* open fan: close it with the in-coming half-edge */
                t->ring[total + count++] = -1 - (int32_t)prev3(h);
                t->vflags[v] = SRM_VERTEX_BOUNDARY;
                break;
            }
            h = (uint32_t)back;
            if (h == start) break;
        }
        /* Every out-going half-edge must be on the one fan. */
        if (count - (t->vflags[v] ? 1u : 0u) != deg) return SRM_E_CORRUPT;
        if (!t->vflags[v] && boundary_out == 0 && h != start) return SRM_E_CORRUPT;
        if (t->vflags[v] != (boundary_out ? SRM_VERTEX_BOUNDARY : 0u)) return SRM_E_CORRUPT;
        total += count;
    }
    t->ring_start[num_vertices] = total;
    srm_arena_reset(ws, mark);
    return SRM_OK;
}
