/*
 * lattice.c - points, vertex numbers and the butterfly prediction of the
 * semi-regular mesh (container spec, sections 4.2 to 4.5).
 */
#include "lattice.h"

/* R_k as changes of (b0, b1, b2); R_0 runs from corner 0 to corner 1 and
 * each next direction is 60 degrees counter-clockwise from the last. */
static const int8_t kDir[6][3] = {
    {-1, 1, 0}, {-1, 0, 1}, {0, -1, 1}, {1, -1, 0}, {1, 0, -1}, {0, 1, -1}};

/* Modified-butterfly weights of Zorin, Schroeder and Sweldens for an
 * interior vertex of valence k next to a regular one, in units of 2^-16,
 * round(65536 * s_j): ring neighbour j counted counter-clockwise from the
 * other end of the edge. The centre weight is 65536 minus their sum. */
static const int32_t kZorin3[3] = {27307, -5461, -5461};
static const int32_t kZorin4[4] = {24576, 0, -8192, 0};
static const int32_t kZorin5[5] = {22938, 2025, -5302, -5302, 2025};
static const int32_t kZorin7[7] = {16384, 7136, -3960, -3176, -3176, -3960, 7136};
static const int32_t kZorin8[8] = {14336, 7841, -2048, -3745, -2048, -3745, -2048, 7841};
static const int32_t kZorin9[9] = {12743, 8031, -336, -3641, -2233, -2233, -3641, -336, 8031};
static const int32_t kZorin10[10] = {11469, 7953, 1013, -3038, -2651, -1638, -2651, -3038, 1013, 7953};
static const int32_t kZorin11[11] = {10426, 7739, 2014, -2217, -2836, -1721, -1721, -2836, -2217, 2014, 7739};
static const int32_t kZorin12[12] = {9557, 7460, 2731, -1365, -2731, -1999, -1365, -1999, -2731, -1365, 2731, 7460};
static const int32_t kZorin13[13] = {8822, 7156, 3230, -579, -2414, -2209, -1403, -1403, -2209, -2414, -579, 3230, 7156};
static const int32_t kZorin14[14] = {8192, 6847, 3568, 103, -1980, -2269, -1588, -1170, -1588, -2269, -1980, 103, 3568, 6847};
static const int32_t kZorin15[15] = {7646, 6545, 3787, 675, -1501, -2185, -1767, -1186, -1186, -1767, -2185, -1501, 675, 3787, 6545};
static const int32_t kZorin16[16] = {7168, 6256, 3920, 1143, -1024, -1992, -1872, -1312, -1024, -1312, -1872, -1992, -1024, 1143, 3920, 6256};

static const int32_t *zorin_weights(uint32_t k)
{
    static const int32_t *const table[SRM_MAX_VALENCE + 1] = {
        0, 0, 0, kZorin3, kZorin4, kZorin5, 0, kZorin7, kZorin8, kZorin9,
        kZorin10, kZorin11, kZorin12, kZorin13, kZorin14, kZorin15, kZorin16};
    return k <= SRM_MAX_VALENCE ? table[k] : 0;
}

void srm_pt_step(srm_pt *p, int dir, int32_t s)
{
    const int d = ((dir % 6) + 6) % 6;
    int k;
    for (k = 0; k < 3; ++k) p->b[k] += s * kDir[d][k];
}

int srm_pt_dir(const srm_pt *p, const srm_pt *q, int32_t s)
{
    int d, k;
    for (d = 0; d < 6; ++d) {
        for (k = 0; k < 3; ++k)
            if (q->b[k] - p->b[k] != s * kDir[d][k]) break;
        if (k == 3) return d;
    }
    return -1;
}

/* srm_pt_normalize(); with cut, a crease edge is not crossed either (the
 * predictions see the surface as ending there, 4.4). Inline into its two
 * wrappers, each with cut a constant. */
static inline int cross_edge(const srm_topo *t, srm_pt *p, int cut)
{
    int k, neg = -1, count = 0;
    int32_t twin, a, c, nb[3];
    uint32_t g, jg;
    for (k = 0; k < 3; ++k)
        if (p->b[k] < 0) {
            neg = k;
            ++count;
        }
    if (count == 0) return 1;
    if (count > 1) return 0;
    /* The point lies beyond the edge opposite corner neg, that is beyond
     * half-edge (neg + 1) -> (neg + 2). Across it, in the twin face, the two
     * shared corners gain the (negative) weight and the far corner takes
     * minus that weight: the lattice continues flat across the edge. */
    twin = t->twin[3 * p->f + (uint32_t)(neg + 1) % 3];
    if (twin < 0 || (cut && srm_he_cut(t, 3 * p->f + (uint32_t)(neg + 1) % 3))) return 0;
    g = (uint32_t)twin / 3;
    jg = (uint32_t)twin % 3; /* twin runs from corner neg+2 to corner neg+1 */
    a = p->b[(neg + 1) % 3];
    c = p->b[(neg + 2) % 3];
    nb[(jg + 1) % 3] = a + p->b[neg];
    nb[jg] = c + p->b[neg];
    nb[(jg + 2) % 3] = -p->b[neg];
    if (nb[0] < 0 || nb[1] < 0 || nb[2] < 0) return 0;
    p->f = g;
    p->b[0] = nb[0];
    p->b[1] = nb[1];
    p->b[2] = nb[2];
    return 1;
}

int srm_pt_normalize(const srm_topo *t, srm_pt *p) { return cross_edge(t, p, 0); }

static int pred_normalize(const srm_topo *t, srm_pt *p) { return cross_edge(t, p, 1); }

uint32_t srm_lattice_vertex_count(const srm_topo *t, uint32_t n)
{
    const uint64_t inner = (uint64_t)(n - 1) * (n - 2) / 2;
    const uint64_t v = t->num_vertices + (uint64_t)t->num_edges * (n - 1) + (uint64_t)t->num_faces * inner;
    return v > 0x7FFFFFFFu ? 0 : (uint32_t)v;
}

uint32_t srm_pt_vid(const srm_topo *t, uint32_t n, const srm_pt *p)
{
    return srm_face_vid(t, n, p->f, p->b[0], p->b[1], p->b[2]);
}

static int corner_of(const srm_pt *p)
{
    int k, zeros = 0, nz = -1;
    for (k = 0; k < 3; ++k) {
        if (p->b[k] == 0) ++zeros;
        else nz = k;
    }
    return zeros == 2 ? nz : -1;
}

/* The lattice point at distance s from base vertex v along ring entry r. */
static srm_pt ring_entry_point(int32_t entry, int32_t n, int32_t s)
{
    srm_pt q;
    const uint32_t h = entry >= 0 ? (uint32_t)entry : (uint32_t)(-1 - entry);
    const uint32_t j = h % 3, tail = entry >= 0 ? j : (j + 1) % 3, head = entry >= 0 ? (j + 1) % 3 : j;
    q.f = h / 3;
    q.b[0] = q.b[1] = q.b[2] = 0;
    q.b[tail] = n - s;
    q.b[head] = s;
    return q;
}

#define RING_MAX (SRM_MAX_VALENCE > 6 ? SRM_MAX_VALENCE : 6)

typedef struct ring {
    srm_pt pt[RING_MAX];
    int count;    /* points in pt, starting at the other end of the edge */
    int regular;  /* interior, valence 6, every point present */
    int extra;    /* interior base vertex of tabled valence other than 6 */
} ring;

/* Counter-clockwise 1-ring of x at spacing s, starting at y. */
static void ring_of(const srm_topo *t, int32_t n, const srm_pt *x, const srm_pt *y, int32_t s, ring *r)
{
    const int c = corner_of(x);
    int i;
    r->count = 0;
    r->regular = r->extra = 0;
    if (c < 0) {
        const int d0 = srm_pt_dir(x, y, s);
        int present = 0;
        for (i = 0; i < 6; ++i) {
            r->pt[i] = *x;
            srm_pt_step(&r->pt[i], d0 + i, s);
            present += pred_normalize(t, &r->pt[i]);
        }
        r->count = 6;
        r->regular = present == 6;
        return;
    } else {
        const uint32_t v = t->faces[3 * x->f + (uint32_t)c];
        const uint32_t k = srm_vertex_valence(t, v), first = t->ring_start[v];
        const uint32_t want = srm_pt_vid(t, (uint32_t)n, y);
        uint32_t m;
        if (t->vflags[v] & (SRM_VERTEX_BOUNDARY | SRM_VERTEX_CREASE)) return; /* no interior rule applies */
        if (k > RING_MAX) return;
        for (m = 0; m < k; ++m) {
            srm_pt q = ring_entry_point(t->ring[first + m], n, s);
            if (srm_pt_vid(t, (uint32_t)n, &q) == want) break;
        }
        if (m == k) return;
        for (i = 0; i < (int)k; ++i)
            r->pt[i] = ring_entry_point(t->ring[first + (m + (uint32_t)i) % k], n, s);
        r->count = (int)k;
        r->regular = k == 6;
        r->extra = k != 6 && k >= 3 && zorin_weights(k) != 0;
    }
}

/* The half-edge of ring entry e. */
static uint32_t entry_he(int32_t e) { return e >= 0 ? (uint32_t)e : (uint32_t)(-1 - e); }

/* Ring entry k of base vertex v, at the other end of the line (boundary or
 * crease) that runs through v along ring entry `from`: the line's other
 * entry when v has exactly two, or -1 (a corner: 4.4). */
static int32_t line_next_entry(const srm_topo *t, uint32_t v, uint32_t from)
{
    const uint32_t first = t->ring_start[v], end = t->ring_start[v + 1];
    uint32_t m, count = 0;
    int32_t other = -1;
    if (!(t->vflags[v] & (SRM_VERTEX_BOUNDARY | SRM_VERTEX_CREASE))) return -1;
    if (!srm_he_cut(t, entry_he(t->ring[from]))) return -1;
    for (m = first; m < end; ++m)
        if (srm_he_cut(t, entry_he(t->ring[m]))) {
            ++count;
            if (m != from) other = (int32_t)m;
        }
    return count == 2 ? other : -1;
}

/* The line neighbour of x other than y (x and y on a boundary or crease
 * edge). */
static int boundary_next(const srm_topo *t, int32_t n, const srm_pt *x, const srm_pt *y,
                         int away, int32_t s, srm_pt *out)
{
    const int c = corner_of(x);
    if (c < 0) {
        *out = *x;
        srm_pt_step(out, away, s);
        return pred_normalize(t, out);
    } else {
        const uint32_t v = t->faces[3 * x->f + (uint32_t)c];
        const uint32_t first = t->ring_start[v], end = t->ring_start[v + 1];
        const uint32_t want = srm_pt_vid(t, (uint32_t)n, y);
        uint32_t m;
        int32_t k;
        for (m = first; m < end; ++m) {
            const srm_pt a = ring_entry_point(t->ring[m], n, s);
            if (srm_pt_vid(t, (uint32_t)n, &a) == want) break;
        }
        if (m == end || (k = line_next_entry(t, v, m)) < 0) return 0;
        *out = ring_entry_point(t->ring[k], n, s);
        return 1;
    }
}

static void add(int64_t acc[3], const int32_t *pos, const srm_topo *t, uint32_t n,
                const srm_pt *p, int64_t w)
{
    const int32_t *x = pos + 3 * (size_t)srm_pt_vid(t, n, p);
    acc[0] += w * x[0];
    acc[1] += w * x[1];
    acc[2] += w * x[2];
}

/* k-point rule at extraordinary x, weights summing to 65536. */
static void add_zorin(int64_t acc[3], const int32_t *pos, const srm_topo *t, uint32_t n,
                      const srm_pt *x, const ring *r)
{
    const int32_t *w = zorin_weights((uint32_t)r->count);
    int64_t centre = 65536;
    int j;
    for (j = 0; j < r->count; ++j) {
        add(acc, pos, t, n, &r->pt[j], w[j]);
        centre -= w[j];
    }
    add(acc, pos, t, n, x, centre);
}

/* floor(v / 2^shift) for |v| < 2^61 (predictions sum at most about 2^50):
 * v moved up by 2^61, a multiple of 2^shift, so that an unsigned shift
 * floors it, whatever the sign, without a branch. */
static int32_t floor_shift(int64_t v, int shift)
{
    const uint64_t bias = (uint64_t)1 << 61;
    return (int32_t)((int64_t)(((uint64_t)v + bias) >> shift) - (int64_t)(bias >> shift));
}

/* Edge p -> q's spacing s and direction, and the opposite points of its
 * triangles: a on the left, b on the right, brought into their faces.
 * Returns which exist: bit 0 for a, bit 1 for b. */
static int edge_sides(const srm_topo *t, const srm_pt *p, const srm_pt *q, int32_t *s, int *dir, srm_pt *a,
                      srm_pt *b)
{
    int k, sides = 0;
    *s = 0;
    for (k = 0; k < 3; ++k) {
        const int32_t d = q->b[k] - p->b[k];
        if (d > *s) *s = d;
    }
    *dir = srm_pt_dir(p, q, *s);
    *a = *b = *p;
    srm_pt_step(a, *dir + 1, *s);
    srm_pt_step(b, *dir + 5, *s);
    if (pred_normalize(t, a)) sides |= 1;
    if (pred_normalize(t, b)) sides |= 2;
    return sides;
}

void srm_predict(const srm_topo *t, uint32_t n, const int32_t *pos, const srm_pt *p,
                 const srm_pt *q, int32_t out[3])
{
    int64_t acc[3] = {0, 0, 0};
    int shift = 16, k, dir;
    int32_t s;
    srm_pt a, b;
    const int sides = edge_sides(t, p, q, &s, &dir, &a, &b);
    if (sides != 3) {
        /* A boundary edge: the 4-point rule along the boundary. */
        srm_pt pp, qn;
        if (boundary_next(t, (int32_t)n, p, q, dir + 3, s, &pp) &&
            boundary_next(t, (int32_t)n, q, p, dir, s, &qn)) {
            add(acc, pos, t, n, &pp, -4096);
            add(acc, pos, t, n, p, 36864);
            add(acc, pos, t, n, q, 36864);
            add(acc, pos, t, n, &qn, -4096);
        } else {
            add(acc, pos, t, n, p, 32768);
            add(acc, pos, t, n, q, 32768);
        }
    } else {
        ring rp, rq;
        ring_of(t, (int32_t)n, p, q, s, &rp);
        ring_of(t, (int32_t)n, q, p, s, &rq);
        if (rp.regular && rq.regular) { /* the 8-point butterfly */
            add(acc, pos, t, n, p, 32768);
            add(acc, pos, t, n, q, 32768);
            add(acc, pos, t, n, &a, 8192);
            add(acc, pos, t, n, &b, 8192);
            add(acc, pos, t, n, &rp.pt[2], -4096);
            add(acc, pos, t, n, &rp.pt[4], -4096);
            add(acc, pos, t, n, &rq.pt[2], -4096);
            add(acc, pos, t, n, &rq.pt[4], -4096);
        } else if (rp.extra && rq.regular) {
            add_zorin(acc, pos, t, n, p, &rp);
        } else if (rp.regular && rq.extra) {
            add_zorin(acc, pos, t, n, q, &rq);
        } else if (rp.extra && rq.extra) { /* the mean of both k-point rules */
            add_zorin(acc, pos, t, n, p, &rp);
            add_zorin(acc, pos, t, n, q, &rq);
            shift = 17;
        } else { /* anything else: the edge and its two opposite vertices */
            add(acc, pos, t, n, p, 24576);
            add(acc, pos, t, n, q, 24576);
            add(acc, pos, t, n, &a, 8192);
            add(acc, pos, t, n, &b, 8192);
        }
    }
    for (k = 0; k < 3; ++k) out[k] = floor_shift(acc[k] + ((int64_t)1 << (shift - 1)), shift);
}

void srm_edge_stencil(const srm_topo *t, uint32_t n, const srm_pt *p, const srm_pt *q, uint32_t out[4])
{
    int32_t s;
    int dir;
    srm_pt a, b;
    const int sides = edge_sides(t, p, q, &s, &dir, &a, &b);
    out[0] = srm_pt_vid(t, n, p);
    out[1] = srm_pt_vid(t, n, q);
    out[2] = sides & 1 ? srm_pt_vid(t, n, &a) : SRM_NO_VERTEX;
    out[3] = sides & 2 ? srm_pt_vid(t, n, &b) : SRM_NO_VERTEX;
}

void srm_for_each_edge(const srm_topo *t, uint32_t n, uint32_t spacing, srm_edge_fn fn, void *ctx)
{
    const int32_t N = (int32_t)n, S = (int32_t)spacing;
    uint32_t f;
    for (f = 0; f < t->num_faces; ++f) {
        int32_t i, j, c;
        srm_pt p, q, m;
        p.f = q.f = m.f = f;
#define EMIT()                                                          \
    do {                                                                \
        m.b[0] = (p.b[0] + q.b[0]) / 2;                                 \
        m.b[1] = (p.b[1] + q.b[1]) / 2;                                 \
        m.b[2] = (p.b[2] + q.b[2]) / 2;                                 \
        fn(ctx, &p, &q, srm_pt_vid(t, n, &m));                          \
    } while (0)
        /* Family 0: parallel to corner 0 -> 1; j = 0 lies on half-edge 3f. */
        for (j = 0; j <= N - S; j += S)
            for (i = 0; i <= N - S - j; i += S) {
                if (j == 0 && t->edge_he[t->edge_of[3 * f]] != 3 * f) continue;
                p.b[0] = N - i - j; p.b[1] = i; p.b[2] = j;
                q = p;
                srm_pt_step(&q, 0, S);
                EMIT();
            }
        /* Family 1: parallel to corner 1 -> 2; i + j = N lies on 3f + 1. */
        for (c = S; c <= N; c += S)
            for (i = S; i <= c; i += S) {
                if (c == N && t->edge_he[t->edge_of[3 * f + 1]] != 3 * f + 1) continue;
                p.b[0] = N - c; p.b[1] = i; p.b[2] = c - i;
                q = p;
                srm_pt_step(&q, 2, S);
                EMIT();
            }
        /* Family 2: parallel to corner 2 -> 0; i = 0 lies on 3f + 2. */
        for (i = 0; i <= N - S; i += S)
            for (j = S; j <= N - i; j += S) {
                if (i == 0 && t->edge_he[t->edge_of[3 * f + 2]] != 3 * f + 2) continue;
                p.b[0] = N - i - j; p.b[1] = i; p.b[2] = j;
                q = p;
                srm_pt_step(&q, 4, S);
                EMIT();
            }
#undef EMIT
    }
}

/* ---- predictions a level at a time ---------------------------------------- */

#define NO_VERTEX SRM_NO_VERTEX

/* The scratch: the vertex at spacing S along every ring entry of every base
 * vertex (ring_start[num_vertices] <= 3 num_faces + num_vertices entries),
 * then a table of the points (i, j) = (b1, b2) / S of one face, -1 <= i, j
 * and b0 / S = m - i - j >= -1, row stride m + 3. */
size_t srm_predict_scratch_size(uint32_t n, uint32_t num_faces, uint32_t num_vertices)
{
    const size_t w = (size_t)n / 2 + 3;
    return srm_ws_add(srm_ws_array((size_t)num_faces * 3u + num_vertices, sizeof(uint32_t)),
                      srm_ws_array(w * w, sizeof(uint32_t)));
}

/* A face's table holds the vertex of each of its points as ring_of() and
 * srm_predict() find it: in the face, or across one edge as
 * pred_normalize() brings it there, or none. For the latter, the face
 * across edge k of face f (the edge opposite corner k): the twin
 * half-edge's face and corner, or none when the edge is cut (a boundary or
 * a crease: 4.4). */
typedef struct across {
    uint32_t g;
    int open;
    uint8_t head, tail, far; /* the twin's corners: the edge's two ends (see below) and the third */
} across;

static void face_across(const srm_topo *t, uint32_t f, across out[3])
{
    uint32_t k;
    for (k = 0; k < 3; ++k) {
        const uint32_t h = 3 * f + (k + 1) % 3;
        const uint32_t tw = (uint32_t)t->twin[h], jg = tw % 3;
        out[k].open = !srm_he_cut(t, h);
        out[k].g = out[k].open ? tw / 3 : 0;
        /* The twin runs from corner k + 2 to corner k + 1: its corner jg
         * is our k + 2, jg + 1 our k + 1 (cross_edge()). */
        out[k].head = (uint8_t)((jg + 1) % 3);
        out[k].tail = (uint8_t)jg;
        out[k].far = (uint8_t)((jg + 2) % 3);
    }
}

/* The vertices of the m + 2 points one step beyond edge k of a face (x:
 * across that edge), b_k = -S, at b_(k+1) = (a0 + u da) S for u = 0 ..
 * m + 1, into out[0], out[stride], ...: through the face across the edge,
 * as pred_normalize() brings them there, where the twin runs from corner
 * k + 2 to corner k + 1 and a point's weights are b_(k+1) - S at its head,
 * b_(k+2) - S at its tail and S at its far corner. So u = 0 and m + 1 lie
 * beyond the twin too (none), u = 1 and m on its edges, and the others
 * inside it, numbered from weights linear in u. */
static void across_row(const srm_topo *t, uint32_t n, const across *x, int32_t m, int32_t S, int32_t a0, int32_t da,
                       uint32_t *out, int32_t stride)
{
    int32_t base[3], step[3], u, c;
    uint32_t first;
    out[0] = out[(m + 1) * stride] = NO_VERTEX;
    if (!x->open) {
        for (u = 1; u <= m; ++u) out[u * stride] = NO_VERTEX;
        return;
    }
    /* b_(k+2) = (m + 1) S - b_(k+1). */
    base[x->head] = (a0 - 1) * S;
    step[x->head] = da * S;
    base[x->tail] = (m - a0) * S;
    step[x->tail] = -da * S;
    base[x->far] = S;
    step[x->far] = 0;
    first = srm_face_first(t, n, x->g);
    for (c = 1; c <= m; c += m > 1 ? m - 1 : 1)
        out[c * stride] = srm_face_vid_at(t, n, x->g, first, base[0] + c * step[0], base[1] + c * step[1],
                                          base[2] + c * step[2]);
    for (u = 2; u < m; ++u)
        out[u * stride] = srm_inner_vid(first, n, (uint32_t)(base[1] + u * step[1]), (uint32_t)(base[2] + u * step[2]));
}

/* The table of face f at spacing S (m = n / S steps): entry (i + 1) W + j + 1,
 * W = m + 3, is the vertex of the point S (m - i - j, i, j), for
 * -1 <= i, j and -1 <= m - i - j <= m + 1. Filled by kind of point rather
 * than by a test of each (which the rows' lengths kept mispredicting): the
 * points inside the face, numbered column by column (4.2), so by steps of
 * S; those on its edges (a weight 0); those one step beyond an edge (a
 * weight -S, the only negative one). */
static void face_table(const srm_topo *t, uint32_t n, uint32_t f, int32_t m, int32_t S, uint32_t *g)
{
    const int32_t W = m + 3;
    uint32_t *e = g + W + 1; /* the entry of (0, 0) */
    across x[3];
    int32_t i, j;
    face_across(t, f, x);
    for (i = 1; i < m - 1; ++i) {
        const uint32_t col = srm_face_vid(t, n, f, (m - i - 1) * S, i * S, S);
        for (j = 1; j < m - i; ++j) e[i * W + j] = col + (uint32_t)((j - 1) * S);
    }
    for (j = 0; j <= m; ++j) e[j] = srm_border_vid(t, n, f, (m - j) * S, 0, j * S);
    for (i = 1; i <= m; ++i) e[i * W] = srm_border_vid(t, n, f, (m - i) * S, i * S, 0);
    for (i = 1; i < m; ++i) e[i * W + m - i] = srm_border_vid(t, n, f, 0, i * S, (m - i) * S);
    across_row(t, n, &x[1], m, S, 0, 1, e - W, 1);
    across_row(t, n, &x[2], m, S, m + 1, -1, e - 1, W);
    across_row(t, n, &x[0], m, S, 0, 1, e + m + 1, W - 1);
}

static void acc_add(int64_t acc[3], const int32_t *pos, uint32_t vid, int64_t w)
{
    const int32_t *x = pos + 3 * (size_t)vid;
    acc[0] += w * x[0];
    acc[1] += w * x[1];
    acc[2] += w * x[2];
}

/* The corner (0, 1, 2) that point (i, j) of a face of m steps is, or -1. */
static int corner_at(int32_t m, int32_t i, int32_t j)
{
    const int32_t b0 = m - i - j;
    if (i == 0 && j == 0) return 0;
    if (b0 == 0 && j == 0) return 1;
    if (b0 == 0 && i == 0) return 2;
    return -1;
}

/* What the predictions need of a ring (ring_of() of the general path). */
typedef struct vring {
    const uint32_t *v; /* ring points from the other end, v[(start + i) % count] */
    uint32_t start, count;
    int regular, extra;
} vring;

/* ring_of() for a corner at base vertex x whose other end has vertex
 * `want`: its ring entries rotated to start there. */
static void corner_ring(const srm_topo *t, const uint32_t *rv, uint32_t x, uint32_t want, vring *r)
{
    const uint32_t k = srm_vertex_valence(t, x), first = t->ring_start[x];
    uint32_t m;
    r->count = 0;
    r->regular = r->extra = 0;
    if (t->vflags[x] & (SRM_VERTEX_BOUNDARY | SRM_VERTEX_CREASE)) return;
    if (k > RING_MAX) return;
    for (m = 0; m < k && rv[first + m] != want; ++m) {}
    if (m == k) return;
    r->v = rv + first;
    r->start = m;
    r->count = k;
    r->regular = k == 6;
    r->extra = k != 6 && k >= 3 && zorin_weights(k) != 0;
}

static uint32_t ring_point(const vring *r, uint32_t i) { return r->v[(r->start + i) % r->count]; }

/* boundary_next() for a corner at base vertex x whose other end is `want`. */
static uint32_t corner_boundary_next(const srm_topo *t, const uint32_t *rv, uint32_t x, uint32_t want)
{
    const uint32_t first = t->ring_start[x], end = t->ring_start[x + 1];
    uint32_t m;
    int32_t k;
    if (!(t->vflags[x] & (SRM_VERTEX_BOUNDARY | SRM_VERTEX_CREASE))) return NO_VERTEX;
    for (m = first; m < end && rv[m] != want; ++m) {}
    if (m == end || (k = line_next_entry(t, x, m)) < 0) return NO_VERTEX;
    return rv[k];
}

/* add_zorin() on a ring of vertex numbers. */
static void acc_zorin(int64_t acc[3], const int32_t *pos, uint32_t x, const vring *r)
{
    const int32_t *w = zorin_weights(r->count);
    int64_t centre = 65536;
    uint32_t j;
    for (j = 0; j < r->count; ++j) {
        acc_add(acc, pos, ring_point(r, j), w[j]);
        centre -= w[j];
    }
    acc_add(acc, pos, x, centre);
}

typedef struct level_ctx {
    const srm_topo *t;
    uint32_t n;
    const int32_t *pos;
    srm_pred_fn fn;
    void *ctx;
    const uint32_t *rv; /* per ring entry: the vertex at distance S along it */
    const uint32_t *g;  /* the face's table */
    int32_t dr[12];     /* R_(k mod 6) in table steps, k < 12 */
    uint32_t f, face_first; /* the face walked and srm_face_first() of it */
    uint32_t num_vertices;  /* t->num_vertices, held here: the callbacks' stores could alias t's */
    int32_t m, S;
    const uint8_t *dirty; /* srm_level_mask's, or null */
    srm_mark_fn mark;
} level_ctx;

static int bit_set(const uint8_t *bits, uint32_t v) { return v != NO_VERTEX && (bits[v >> 3] >> (v & 7u) & 1u); }

static int ring_dirty(const level_ctx *L, uint32_t x)
{
    uint32_t e;
    for (e = L->t->ring_start[x]; e < L->t->ring_start[x + 1]; ++e)
        if (bit_set(L->dirty, L->rv[e])) return 1;
    return 0;
}

/* Whether the prediction of edge (ip -> iq in the table, direction d) or its
 * frame stencil may read a vertex whose bit is set: the vertices
 * predict_edge() reads, with a corner's whole ring (of which a regular
 * corner's rule reads five points). */
static int reads_dirty(const level_ctx *L, int32_t ip, int32_t iq, int d, int cp, int cq)
{
    const uint32_t *g = L->g;
    const int32_t *dr = L->dr;
    const uint8_t *b = L->dirty;
    const uint32_t a = g[ip + dr[d + 1]], c = g[ip + dr[d + 5]];
    if (bit_set(b, g[ip]) || bit_set(b, g[iq]) || bit_set(b, a) || bit_set(b, c)) return 1;
    if ((cp >= 0 && ring_dirty(L, g[ip])) || (cq >= 0 && ring_dirty(L, g[iq]))) return 1;
    if (a == NO_VERTEX || c == NO_VERTEX) /* a boundary edge: the points beyond p and q along it */
        return (cp < 0 && bit_set(b, g[ip + dr[d + 3]])) || (cq < 0 && bit_set(b, g[iq + dr[d]]));
    return (cp < 0 && (bit_set(b, g[ip + dr[d + 2]]) || bit_set(b, g[ip + dr[d + 4]]))) ||
           (cq < 0 && (bit_set(b, g[iq + dr[d + 5]]) || bit_set(b, g[iq + dr[d + 1]])));
}

/* Edge (pi, pj) -> (pi, pj) + R_d of the face in units of S: srm_predict()
 * with table look-ups for its walks. */
static void predict_edge(const level_ctx *L, int32_t pi, int32_t pj, int d)
{
    const srm_topo *t = L->t;
    const int32_t m = L->m, S = L->S, W = m + 3;
    const int32_t qi = pi + kDir[d][1], qj = pj + kDir[d][2];
    const int32_t mi = (pi + qi) * S / 2, mj = (pj + qj) * S / 2;
    const uint32_t vid = srm_face_vid(t, L->n, L->f, m * S - mi - mj, mi, mj);
    const int32_t ip = (pi + 1) * W + pj + 1, iq = (qi + 1) * W + qj + 1;
    const int cp = corner_at(m, pi, pj), cq = corner_at(m, qi, qj);
    const uint32_t *g = L->g;
    const int32_t *dr = L->dr, *pos = L->pos;
    const uint32_t vp = g[ip], vq = g[iq];
    const uint32_t a = g[ip + dr[d + 1]], b = g[ip + dr[d + 5]];
    int64_t acc[3] = {0, 0, 0};
    int32_t pred[3];
    int c, shift = 16;
    if (L->dirty) {
        const int set = bit_set(L->dirty, vid);
        if (L->mark) {
            if (!set && reads_dirty(L, ip, iq, d, cp, cq))
                L->mark(L->ctx, vid, L->f, mj == 0 ? 0 : mi + mj == m * S ? 1 : mi == 0 ? 2 : -1);
            return;
        }
        if (!set) return;
    }
    if (a == NO_VERTEX || b == NO_VERTEX) {
        /* A boundary edge: p's and q's neighbours along it. */
        const uint32_t pp = cp >= 0 ? corner_boundary_next(t, L->rv, vp, vq) : g[ip + dr[d + 3]];
        const uint32_t qn = cq >= 0 ? corner_boundary_next(t, L->rv, vq, vp) : g[iq + dr[d]];
        if (pp != NO_VERTEX && qn != NO_VERTEX) {
            acc_add(acc, pos, pp, -4096);
            acc_add(acc, pos, vp, 36864);
            acc_add(acc, pos, vq, 36864);
            acc_add(acc, pos, qn, -4096);
        } else {
            acc_add(acc, pos, vp, 32768);
            acc_add(acc, pos, vq, 32768);
        }
    } else {
        /* The rings of p (from q) and of q (from p). For a point inside the
         * face or on its edges: ring points 0, 1 and 5 are q, a, b (p, b, a
         * for q); 2, 3, 4 decide whether it is complete. */
        vring rp, rq;
        uint32_t p2 = NO_VERTEX, p4 = NO_VERTEX, q2 = NO_VERTEX, q4 = NO_VERTEX;
        if (cp >= 0) {
            corner_ring(t, L->rv, vp, vq, &rp);
            if (rp.regular) {
                p2 = ring_point(&rp, 2);
                p4 = ring_point(&rp, 4);
            }
        } else {
            p2 = g[ip + dr[d + 2]];
            p4 = g[ip + dr[d + 4]];
            rp.extra = 0;
            rp.regular = p2 != NO_VERTEX && p4 != NO_VERTEX && g[ip + dr[d + 3]] != NO_VERTEX;
        }
        if (cq >= 0) {
            corner_ring(t, L->rv, vq, vp, &rq);
            if (rq.regular) {
                q2 = ring_point(&rq, 2);
                q4 = ring_point(&rq, 4);
            }
        } else {
            q2 = g[iq + dr[d + 5]];
            q4 = g[iq + dr[d + 1]];
            rq.extra = 0;
            rq.regular = q2 != NO_VERTEX && q4 != NO_VERTEX && g[iq + dr[d]] != NO_VERTEX;
        }
        if (rp.regular && rq.regular) {
            /* The 8-point butterfly: its weights are 4096 times 8, 2 and
             * -1, so (sum + 2^15) / 2^16 is (8 (p + q) + 2 (a + b) - ... + 8) / 16. */
            const int32_t *xp = pos + 3 * (size_t)vp, *xq = pos + 3 * (size_t)vq, *xa = pos + 3 * (size_t)a,
                          *xb = pos + 3 * (size_t)b, *x2 = pos + 3 * (size_t)p2, *x4 = pos + 3 * (size_t)p4,
                          *y2 = pos + 3 * (size_t)q2, *y4 = pos + 3 * (size_t)q4;
            const uint32_t st[4] = {vp, vq, a, b};
            SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
                const int64_t v = 8 * ((int64_t)xp[c] + xq[c]) + 2 * ((int64_t)xa[c] + xb[c]) -
                                  ((int64_t)x2[c] + x4[c] + y2[c] + y4[c]);
                pred[c] = floor_shift(v + 8, 4);
            }
            L->fn(L->ctx, vid, pred, st);
            return;
        } else if (rp.extra && rq.regular) {
            acc_zorin(acc, pos, vp, &rp);
        } else if (rp.regular && rq.extra) {
            acc_zorin(acc, pos, vq, &rq);
        } else if (rp.extra && rq.extra) { /* the mean of both k-point rules */
            acc_zorin(acc, pos, vp, &rp);
            acc_zorin(acc, pos, vq, &rq);
            shift = 17;
        } else {
            acc_add(acc, pos, vp, 24576);
            acc_add(acc, pos, vq, 24576);
            acc_add(acc, pos, a, 8192);
            acc_add(acc, pos, b, 8192);
        }
    }
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) pred[c] = floor_shift(acc[c] + ((int64_t)1 << (shift - 1)), shift);
    {
        const uint32_t st[4] = {vp, vq, a, b};
        L->fn(L->ctx, vid, pred, st);
    }
}

/* The 8-point butterfly of the edge ip -> iq = ip + dr[d] of the table,
 * when it applies on the spot: neither end a base vertex (so neither is a
 * corner of the face, whose ring predict_edge() looks up) and all eight
 * points present, which makes both ends regular (predict_edge()'s
 * rp.regular && rq.regular). Most edges are such; this computes exactly
 * what predict_edge() does for them. Returns 0 otherwise. */
static inline int predict_regular(const level_ctx *L, uint32_t vid, int32_t ip, int d)
{
    const uint32_t *g = L->g + ip, *h = g + L->dr[d];
    const int32_t *dr = L->dr;
    const uint32_t vp = g[0], vq = h[0], a = g[dr[d + 1]], b = g[dr[d + 5]];
    const uint32_t p2 = g[dr[d + 2]], p3 = g[dr[d + 3]], p4 = g[dr[d + 4]];
    const uint32_t q2 = h[dr[d + 5]], q3 = h[dr[d]], q4 = h[dr[d + 1]];
    const uint32_t nv = L->num_vertices;
    if (vp < nv || vq < nv) return 0;
    /* Vertex numbers are below 2^31 (srm_lattice_vertex_count()), so the
     * top bit is set in NO_VERTEX alone: one test for all eight. */
    if ((a | b | p2 | p3 | p4 | q2 | q3 | q4) >> 31) return 0;
    {
        const int32_t *pos = L->pos;
        const int32_t *xp = pos + 3 * (size_t)vp, *xq = pos + 3 * (size_t)vq, *xa = pos + 3 * (size_t)a,
                      *xb = pos + 3 * (size_t)b, *x2 = pos + 3 * (size_t)p2, *x4 = pos + 3 * (size_t)p4,
                      *y2 = pos + 3 * (size_t)q2, *y4 = pos + 3 * (size_t)q4;
        const uint32_t st[4] = {vp, vq, a, b};
        int32_t pred[3];
        int c;
        SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
            const int64_t v = 8 * ((int64_t)xp[c] + xq[c]) + 2 * ((int64_t)xa[c] + xb[c]) -
                              ((int64_t)x2[c] + x4[c] + y2[c] + y4[c]);
            pred[c] = floor_shift(v + 8, 4);
        }
        L->fn(L->ctx, vid, pred, st);
    }
    return 1;
}

/* Edge (pi, pj) -> (pi, pj) + R_d: the 8-point butterfly at once where it
 * applies, else predict_edge(). inner: whether the midpoint lies inside the
 * face, which each family's loops know from their outer index (its one
 * weight that can be 0 is 0 on the face's edge alone), so that the
 * midpoint's number needs no test per edge. */
static inline void edge(const level_ctx *L, int32_t pi, int32_t pj, int d, int inner)
{
    const int32_t m = L->m, S = L->S, W = m + 3, half = (int32_t)((uint32_t)S >> 1);
    /* The midpoint in the level-n lattice; S is even and 2 p + R_d >= 0 in
     * every loop, so no rounding is involved. */
    const int32_t mi = (2 * pi + kDir[d][1]) * half, mj = (2 * pj + kDir[d][2]) * half, m0 = m * S - mi - mj;
    if (!L->dirty &&
        predict_regular(L,
                        inner ? srm_inner_vid(L->face_first, L->n, (uint32_t)mi, (uint32_t)mj)
                              : srm_border_vid(L->t, L->n, L->f, m0, mi, mj),
                        (pi + 1) * W + pj + 1, d))
        return;
    predict_edge(L, pi, pj, d);
}

void srm_predict_level(const srm_topo *t, uint32_t n, uint32_t spacing, const int32_t *pos,
                       srm_pred_fn fn, void *ctx, void *scratch)
{
    srm_predict_level_masked(t, n, spacing, pos, fn, ctx, scratch, 0);
}

void srm_predict_level_masked(const srm_topo *t, uint32_t n, uint32_t spacing, const int32_t *pos,
                              srm_pred_fn fn, void *ctx, void *scratch, const srm_level_mask *mask)
{
    const int32_t N = (int32_t)n, S = (int32_t)spacing, m = N / S, W = m + 3;
    const uint32_t entries = t->ring_start[t->num_vertices];
    uint32_t *rv = (uint32_t *)scratch, *g, f, e;
    level_ctx L;
    int k;
    /* Ring points at spacing S: ring_entry_point() of every entry. */
    for (e = 0; e < entries; ++e) {
        const srm_pt q = ring_entry_point(t->ring[e], N, S);
        rv[e] = srm_face_vid(t, n, q.f, q.b[0], q.b[1], q.b[2]);
    }
    g = (uint32_t *)((uint8_t *)scratch + srm_ws_array(entries ? entries : 1, sizeof(uint32_t)));
    L.t = t;
    L.num_vertices = t->num_vertices;
    L.n = n;
    L.pos = pos;
    L.fn = fn;
    L.ctx = ctx;
    L.rv = rv;
    L.g = g;
    L.m = m;
    L.S = S;
    L.dirty = mask ? mask->dirty : 0;
    L.mark = mask && mask->dirty ? mask->mark : 0;
    /* R_k in table steps: b1 and b2 change by kDir[k][1], kDir[k][2]. */
    for (k = 0; k < 12; ++k) L.dr[k] = kDir[k % 6][1] * W + kDir[k % 6][2];
    for (f = 0; f < t->num_faces; ++f) {
        int32_t i, j, c, j0, c1, i0;
        if (mask && mask->faces && !mask->faces[f]) continue;
        L.f = f;
        L.face_first = srm_face_first(t, n, f);
        face_table(t, n, f, m, S, g);
        /* The loops of srm_for_each_edge(), in units of S. A family's
         * edges on the base edge (its first or last row) are the face's to
         * walk when it holds the edge's first half-edge: that test once a
         * face, as the row the loop starts or ends at. */
        j0 = t->edge_he[t->edge_of[3 * f]] != 3 * f;
        c1 = m - (t->edge_he[t->edge_of[3 * f + 1]] != 3 * f + 1);
        i0 = t->edge_he[t->edge_of[3 * f + 2]] != 3 * f + 2;
        for (j = j0; j < m; ++j)
            for (i = 0; i < m - j; ++i) edge(&L, i, j, 0, j > 0);
        for (c = 1; c <= c1; ++c)
            for (i = 1; i <= c; ++i) edge(&L, i, c - i, 2, c < m);
        for (i = i0; i < m; ++i)
            for (j = 1; j <= m - i; ++j) edge(&L, i, j, 4, i > 0);
    }
}

/* Vertex numbers of the points (i, j) of face f inside it (0 < i, 0 < j,
 * i + j < n) are column by column: (i, j) is column i's start plus j - 1,
 * and column i + 1 starts n - 1 - i after column i (4.2). */
static uint32_t column_start(const srm_topo *t, uint32_t n, uint32_t f, uint32_t i)
{
    return srm_face_vid(t, n, f, (int32_t)(n - i - 1), (int32_t)i, 1);
}

void srm_lattice_triangles(const srm_topo *t, uint32_t n, uint32_t *out)
{
    const int32_t N = (int32_t)n;
    size_t o = 0;
    uint32_t f;
    for (f = 0; f < t->num_faces; ++f) {
        int32_t i, j;
        for (j = 0; j < N; ++j) {
            /* Along the row, a point's right neighbours become the next
             * step's a and c; cs is the start of column i + 1 while it
             * has points inside the face. */
            uint32_t a = srm_face_vid(t, n, f, N - j, 0, j), c = srm_face_vid(t, n, f, N - j - 1, 0, j + 1);
            uint32_t cs = N > 2 ? column_start(t, n, f, 1) : 0;
            i = 0;
            /* Off row 0, up to the last two steps of the row, (i + 1, j)
             * and (i + 1, j + 1) are both inside: the common case. */
            for (; j > 0 && i < N - j - 2; ++i) {
                const uint32_t b = cs + (uint32_t)j - 1u, d = b + 1u;
                out[o] = a;
                out[o + 1] = b;
                out[o + 2] = c;
                out[o + 3] = b;
                out[o + 4] = d;
                out[o + 5] = c;
                o += 6;
                a = b;
                c = d;
                cs += n - 2u - (uint32_t)i;
            }
            for (; i < N - j; ++i) {
                /* (i + 1, j) is inside when j > 0 and i + 1 < N - j. */
                const uint32_t b = j > 0 && i + 1 < N - j ? cs + (uint32_t)j - 1u
                                                          : srm_face_vid(t, n, f, N - i - j - 1, i + 1, j);
                out[o++] = a;
                out[o++] = b;
                out[o++] = c;
                if (i + j < N - 1) {
                    /* (i + 1, j + 1) is inside when i + 1 < N - j - 1. */
                    const uint32_t d = i + 2 < N - j ? cs + (uint32_t)j : srm_face_vid(t, n, f, N - i - j - 2, i + 1, j + 1);
                    out[o++] = b;
                    out[o++] = d;
                    out[o++] = c;
                    c = d;
                }
                a = b;
                cs += n - 2u - (uint32_t)i;
            }
        }
    }
}
