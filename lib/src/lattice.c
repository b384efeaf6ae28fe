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

int srm_pt_normalize(const srm_topo *t, srm_pt *p)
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
    if (twin < 0) return 0;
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

uint32_t srm_lattice_vertex_count(const srm_topo *t, uint32_t n)
{
    const uint64_t inner = (uint64_t)(n - 1) * (n - 2) / 2;
    const uint64_t v = t->num_vertices + (uint64_t)t->num_edges * (n - 1) + (uint64_t)t->num_faces * inner;
    return v > 0x7FFFFFFFu ? 0 : (uint32_t)v;
}

uint32_t srm_pt_vid(const srm_topo *t, uint32_t n, const srm_pt *p)
{
    int k, zeros = 0, zero = 0;
    for (k = 0; k < 3; ++k)
        if (p->b[k] == 0) {
            ++zeros;
            zero = k;
        }
    if (zeros == 2) { /* a corner: the base vertex */
        for (k = 0; k < 3; ++k)
            if (p->b[k] != 0) return t->faces[3 * p->f + (uint32_t)k];
    }
    if (zeros == 1) { /* on the edge opposite corner `zero` */
        const uint32_t h = 3 * p->f + (uint32_t)(zero + 1) % 3;
        const uint32_t e = t->edge_of[h];
        const uint32_t along = (uint32_t)p->b[(zero + 2) % 3]; /* weight of h's head */
        const uint32_t idx = t->edge_he[e] == h ? along : n - along;
        return t->num_vertices + e * (n - 1) + idx - 1;
    }
    {
        const uint32_t i = (uint32_t)p->b[1], j = (uint32_t)p->b[2];
        const uint32_t inner = (n - 1) * (n - 2) / 2;
        return t->num_vertices + t->num_edges * (n - 1) + p->f * inner +
               (i - 1) * (n - 1) - (i - 1) * i / 2 + (j - 1);
    }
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
            present += srm_pt_normalize(t, &r->pt[i]);
        }
        r->count = 6;
        r->regular = present == 6;
        return;
    } else {
        const uint32_t v = t->faces[3 * x->f + (uint32_t)c];
        const uint32_t k = srm_vertex_valence(t, v), first = t->ring_start[v];
        const uint32_t want = srm_pt_vid(t, (uint32_t)n, y);
        uint32_t m;
        if (t->vflags[v] & SRM_VERTEX_BOUNDARY) return; /* no interior rule applies */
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

/* The boundary neighbour of x other than y (x and y on a boundary edge). */
static int boundary_next(const srm_topo *t, int32_t n, const srm_pt *x, const srm_pt *y,
                         int away, int32_t s, srm_pt *out)
{
    const int c = corner_of(x);
    if (c < 0) {
        *out = *x;
        srm_pt_step(out, away, s);
        return srm_pt_normalize(t, out);
    } else {
        const uint32_t v = t->faces[3 * x->f + (uint32_t)c];
        const uint32_t first = t->ring_start[v], last = t->ring_start[v + 1] - 1;
        const uint32_t want = srm_pt_vid(t, (uint32_t)n, y);
        srm_pt a, b;
        if (!(t->vflags[v] & SRM_VERTEX_BOUNDARY)) return 0;
        a = ring_entry_point(t->ring[first], n, s);
        b = ring_entry_point(t->ring[last], n, s);
        if (srm_pt_vid(t, (uint32_t)n, &a) == want) *out = b;
        else if (srm_pt_vid(t, (uint32_t)n, &b) == want) *out = a;
        else return 0;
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

static int32_t floor_shift(int64_t v, int shift)
{
    const int64_t den = (int64_t)1 << shift;
    return (int32_t)(v >= 0 ? v / den : -((-v + den - 1) / den));
}

void srm_predict(const srm_topo *t, uint32_t n, const int32_t *pos, const srm_pt *p,
                 const srm_pt *q, int32_t out[3])
{
    int64_t acc[3] = {0, 0, 0};
    int shift = 16, k, dir;
    int32_t s = 0;
    srm_pt a = *p, b = *p;
    for (k = 0; k < 3; ++k) {
        const int32_t d = q->b[k] - p->b[k];
        if (d > s) s = d;
    }
    dir = srm_pt_dir(p, q, s);
    srm_pt_step(&a, dir + 1, s);
    srm_pt_step(&b, dir + 5, s);
    if (!srm_pt_normalize(t, &a) || !srm_pt_normalize(t, &b)) {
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

void srm_lattice_triangles(const srm_topo *t, uint32_t n, uint32_t *out)
{
    const int32_t N = (int32_t)n;
    size_t o = 0;
    uint32_t f;
    for (f = 0; f < t->num_faces; ++f) {
        int32_t i, j;
        for (j = 0; j < N; ++j)
            for (i = 0; i < N - j; ++i) {
                srm_pt a, b, c, d;
                a.f = b.f = c.f = d.f = f;
                a.b[0] = N - i - j;     a.b[1] = i;     a.b[2] = j;
                b.b[0] = N - i - j - 1; b.b[1] = i + 1; b.b[2] = j;
                c.b[0] = N - i - j - 1; c.b[1] = i;     c.b[2] = j + 1;
                out[o++] = srm_pt_vid(t, n, &a);
                out[o++] = srm_pt_vid(t, n, &b);
                out[o++] = srm_pt_vid(t, n, &c);
                if (i + j < N - 1) {
                    d.b[0] = N - i - j - 2; d.b[1] = i + 1; d.b[2] = j + 1;
                    out[o++] = srm_pt_vid(t, n, &b);
                    out[o++] = srm_pt_vid(t, n, &d);
                    out[o++] = srm_pt_vid(t, n, &c);
                }
            }
    }
}
