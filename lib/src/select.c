/*
 * select.c - choosing chunks for a byte budget (spec/container.md, section 9;
 * not normative: any choice of chunks decodes).
 *
 * Each tree offers the lower convex hull of its points (R(r), F_k G_k(r)) for
 * r from the chunks held to all its chunks, R counted from the held point.
 * A max-heap holds every tree's next hull segment, keyed by its distortion
 * drop per byte; the best segment is taken while it fits. When the best no
 * longer fits, its tree's hull is rebuilt over the points that still fit.
 * O((trees + chunks) log trees).
 *
 * Speed comes from memory: the heap is 4-ary and carries each segment's
 * cost, so testing a segment touches no per-tree data; and a tree's next
 * hull point is found by scanning its few remaining points rather than by
 * building its whole hull, which most trees never walk far along.
 */
#include <string.h>

#include "arena.h"

#define SCAN_POINTS 32 /* up to this many points left: scan, else build the hull */

typedef struct heap_item {
    float key;       /* weighted distortion drop per byte of the next segment */
    uint32_t tree;
    uint32_t cost;   /* bytes of the segment */
    uint32_t first;  /* bytes of its first chunk */
} heap_item;

typedef struct hull_pt {
    uint32_t r;     /* chunks decoded */
    uint32_t bytes; /* bytes from the tree's starting point */
    float g;        /* G_k(r) */
} hull_pt;

typedef struct selector {
    const srm_tables *t;
    const float *weights;
    hull_pt *pts;      /* hull points, each tree in its own slice */
    uint32_t *at;      /* per tree: its slice of pts */
    uint32_t *len;     /* per tree: points in its (partial) hull */
    uint32_t *next;    /* per tree: index of the hull point reached next */
    uint32_t *limit;   /* per tree: for a partial hull, the last point it may reach; 0: full hull */
    heap_item *heap;
    uint32_t heap_size;
} selector;

size_t srm_select_workspace_size(uint32_t num_segments, uint32_t num_chunks)
{
    size_t w = srm_ws_array((size_t)num_chunks + num_segments, sizeof(hull_pt));
    w = srm_ws_add(w, srm_ws_array((size_t)num_segments * 4u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(num_segments, sizeof(heap_item)));
    return srm_ws_add(w, SRM_ALIGN);
}

static float g_at(const srm_tables *t, uint32_t k, uint32_t r)
{
    return r ? t->chunk_g[t->seg_first[k] + r - 1] : t->seg_g0[k];
}

/* Lower hull (monotone chain) of the points from..to of tree k, keeping only
 * segments that lower G. */
static void build_hull(selector *s, uint32_t k, uint32_t from, uint32_t to)
{
    hull_pt *h = s->pts + s->at[k];
    const uint32_t *size = s->t->chunk_size + s->t->seg_first[k];
    uint32_t n = 0, r, bytes = 0;
    for (r = from; r <= to; ++r) {
        hull_pt p;
        if (r > from) bytes += size[r - 1];
        p.r = r;
        p.bytes = bytes;
        p.g = g_at(s->t, k, r);
        if (n > 0 && !(p.g < h[n - 1].g)) continue; /* no gain over the last point */
        /* Drop the last point while it lies on or above the segment from the
         * one before it to p. */
        while (n >= 2) {
            const hull_pt *a = &h[n - 2], *b = &h[n - 1];
            const float lhs = (p.g - a->g) * (float)(b->bytes - a->bytes);
            const float rhs = (b->g - a->g) * (float)(p.bytes - a->bytes);
            if (lhs <= rhs) --n; else break;
        }
        h[n++] = p;
    }
    s->len[k] = n;
    s->next[k] = 1;
    s->limit[k] = 0;
}

/* Only the next hull point from `from`: the point of steepest drop per byte
 * up to `to`, the farthest on ties, as the monotone chain would keep. */
static void scan_next(selector *s, uint32_t k, uint32_t from, uint32_t to)
{
    hull_pt *h = s->pts + s->at[k];
    const uint32_t *size = s->t->chunk_size + s->t->seg_first[k];
    const float g0 = g_at(s->t, k, from);
    uint32_t r, bytes = 0;
    h[0].r = from;
    h[0].bytes = 0;
    h[0].g = g0;
    h[1] = h[0];
    for (r = from + 1; r <= to; ++r) {
        const float gr = s->t->chunk_g[s->t->seg_first[k] + r - 1];
        bytes += size[r - 1];
        /* (gr - g0) / bytes <= (best - g0) / best_bytes, without dividing;
         * a point no lower than the best (an empty chunk after it) never
         * wins a tie, as the full hull would drop it */
        if (gr < g0 && (h[1].r == from ||
                        (gr < h[1].g && (gr - g0) * (float)h[1].bytes <= (h[1].g - g0) * (float)bytes))) {
            h[1].r = r;
            h[1].bytes = bytes;
            h[1].g = gr;
        }
    }
    s->len[k] = h[1].r == from ? 1u : 2u;
    s->next[k] = 1;
    s->limit[k] = to;
}

static void next_points(selector *s, uint32_t k, uint32_t from, uint32_t to)
{
    if (to - from <= SCAN_POINTS) scan_next(s, k, from, to);
    else build_hull(s, k, from, to);
}

static heap_item segment(const selector *s, uint32_t k)
{
    const hull_pt *h = s->pts + s->at[k];
    const uint32_t i = s->next[k];
    const float drop = (h[i - 1].g - h[i].g) / (float)(h[i].bytes - h[i - 1].bytes);
    heap_item it;
    it.key = s->weights ? s->weights[k] * drop : drop;
    it.tree = k;
    it.cost = h[i].bytes - h[i - 1].bytes;
    it.first = s->t->chunk_size[s->t->seg_first[k] + h[i - 1].r];
    return it;
}

/* 4-ary max-heap: half the depth of a binary one, children in one line. */
static void sift_down(selector *s, uint32_t i)
{
    const heap_item it = s->heap[i];
    for (;;) {
        const uint32_t c0 = 4 * i + 1;
        uint32_t c, best;
        if (c0 >= s->heap_size) break;
        best = c0;
        for (c = c0 + 1; c < c0 + 4 && c < s->heap_size; ++c)
            if (s->heap[c].key > s->heap[best].key) best = c;
        if (s->heap[best].key <= it.key) break;
        s->heap[i] = s->heap[best];
        i = best;
    }
    s->heap[i] = it;
}

static void heap_push(selector *s, heap_item it)
{
    uint32_t i = s->heap_size++;
    while (i > 0) {
        const uint32_t p = (i - 1) / 4;
        if (s->heap[p].key >= it.key) break;
        s->heap[i] = s->heap[p];
        i = p;
    }
    s->heap[i] = it;
}

static void heap_pop(selector *s)
{
    s->heap[0] = s->heap[--s->heap_size];
    if (s->heap_size) sift_down(s, 0);
}

/* The tables must be self-consistent before any index becomes a pointer:
 * every segment's chunks inside the per-chunk arrays, and no more hull
 * points in all than the workspace holds. */
static srm_error check_tables(const srm_tables *t)
{
    uint32_t k, j;
    uint64_t sum = 0;
    if (!t || !t->seg_chunks || !t->seg_first || !t->seg_g0 || !t->chunk_size || !t->chunk_g)
        return SRM_E_INVALID_ARGUMENT;
    for (k = 0; k < t->num_segments; ++k) {
        uint64_t bytes = 0;
        if (t->seg_first[k] > t->num_chunks || t->seg_chunks[k] > t->num_chunks - t->seg_first[k])
            return SRM_E_INVALID_ARGUMENT;
        sum += t->seg_chunks[k];
        /* A segment's bytes are counted in 32 bits. */
        for (j = 0; j < t->seg_chunks[k]; ++j) bytes += t->chunk_size[t->seg_first[k] + j];
        if (bytes > 0xFFFFFFFFu) return SRM_E_INVALID_ARGUMENT;
    }
    return sum <= t->num_chunks ? SRM_OK : SRM_E_INVALID_ARGUMENT;
}

static uint32_t held_of(const srm_tables *t, const uint32_t *held, uint32_t k)
{
    return held ? held[k] : t->seg_held ? t->seg_held[k] : 0;
}

srm_error srm_select(const srm_tables *t, const float *weights, const uint32_t *held, uint64_t budget,
                     void *workspace, size_t workspace_size, uint32_t *target, uint64_t *spent)
{
    srm_arena ws;
    selector s;
    uint32_t k, j, at = 0, smallest = 0xFFFFFFFFu;
    uint64_t used = 0;
    srm_error e;
    if (!target) return SRM_E_INVALID_ARGUMENT;
    if ((e = check_tables(t)) != SRM_OK) return e;
    if (workspace_size < srm_select_workspace_size(t->num_segments, t->num_chunks)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    memset(&s, 0, sizeof s);
    s.t = t;
    s.weights = weights;
    s.pts = (hull_pt *)srm_arena_alloc(&ws, ((size_t)t->num_chunks + t->num_segments) * sizeof(hull_pt));
    s.at = (uint32_t *)srm_arena_alloc(&ws, (size_t)t->num_segments * 4u * sizeof(uint32_t));
    s.heap = (heap_item *)srm_arena_alloc(&ws, (size_t)t->num_segments * sizeof(heap_item));
    if (!s.pts || !s.at || !s.heap) return SRM_E_WORKSPACE_TOO_SMALL;
    s.len = s.at + t->num_segments;
    s.next = s.len + t->num_segments;
    s.limit = s.next + t->num_segments;
    for (k = 0; k < t->num_segments; ++k) {
        const uint32_t h = held_of(t, held, k);
        if (h > t->seg_chunks[k]) return SRM_E_INVALID_ARGUMENT;
        if (weights && !(weights[k] >= 0.0f && weights[k] <= 3.4e38f)) return SRM_E_INVALID_ARGUMENT;
        target[k] = h;
        s.at[k] = at;
        at += t->seg_chunks[k] + 1; /* a hull has at most the tree's points */
    }
    for (k = 0; k < t->num_segments; ++k) /* the smallest known chunk not held */
        for (j = target[k]; j < t->seg_chunks[k]; ++j)
            if (t->chunk_size[t->seg_first[k] + j] < smallest) smallest = t->chunk_size[t->seg_first[k] + j];
    /* Every tree's first segment, then one heapify: O(trees + chunks). */
    for (k = 0; k < t->num_segments; ++k) {
        if (target[k] == t->seg_chunks[k] || (weights && weights[k] == 0.0f)) continue;
        next_points(&s, k, target[k], t->seg_chunks[k]);
        if (s.len[k] >= 2) s.heap[s.heap_size++] = segment(&s, k);
    }
    for (k = s.heap_size; k-- > 0;) sift_down(&s, k);
    /* Stop as soon as not even the smallest chunk fits. */
    while (s.heap_size && budget - used >= smallest) {
        const heap_item it = s.heap[0];
        const uint32_t tr = it.tree;
        if (it.cost <= budget - used) {
            used += it.cost;
            target[tr] = s.pts[s.at[tr] + s.next[tr]].r;
            if (s.limit[tr]) next_points(&s, tr, target[tr], s.limit[tr]); /* a partial hull */
            else ++s.next[tr];
            if (s.next[tr] < s.len[tr]) { /* the tree's next segment takes its place */
                s.heap[0] = segment(&s, tr);
                sift_down(&s, 0);
            } else {
                heap_pop(&s);
            }
        } else {
            /* Too big: rebuild over the points that still fit, unless not
             * even the tree's next chunk does. */
            const uint32_t *size = t->chunk_size + t->seg_first[tr];
            uint32_t last = target[tr];
            uint64_t bytes = 0;
            heap_pop(&s);
            if (it.first > budget - used) continue;
            while (last < t->seg_chunks[tr] && bytes + size[last] <= budget - used) bytes += size[last++];
            next_points(&s, tr, target[tr], last);
            if (s.len[tr] >= 2) heap_push(&s, segment(&s, tr));
        }
    }
    if (spent) *spent = used;
    return SRM_OK;
}

srm_error srm_select_ranges(const srm_tables *t, const uint32_t *held, const uint32_t *target,
                            srm_range *ranges, uint32_t max_ranges, uint32_t *num_ranges)
{
    uint32_t k, j, n = 0, most = 0;
    uint64_t last_end = 0;
    srm_error e;
    if (!target || !num_ranges || (max_ranges && !ranges)) return SRM_E_INVALID_ARGUMENT;
    if ((e = check_tables(t)) != SRM_OK) return e;
    if (!t->chunk_offset) return SRM_E_INVALID_ARGUMENT;
    for (k = 0; k < t->num_segments; ++k) {
        if (target[k] > t->seg_chunks[k] || target[k] < held_of(t, held, k)) return SRM_E_INVALID_ARGUMENT;
        if (target[k] > most) most = target[k];
    }
    /* Chunk j of every segment, then chunk j + 1: the file's order when
     * layers are laid out one after another, as a container's are. */
    for (j = 0; j < most; ++j)
        for (k = 0; k < t->num_segments; ++k) {
            const uint32_t c = t->seg_first[k] + j;
            uint64_t from;
            if (j < held_of(t, held, k) || j >= target[k] || t->chunk_size[c] == 0) continue;
            from = t->chunk_offset[c];
            if (n > 0 && last_end == from) { /* adjacent: one request */
                if (n <= max_ranges) ranges[n - 1].size += t->chunk_size[c];
            } else {
                if (n < max_ranges) {
                    ranges[n].offset = from;
                    ranges[n].size = t->chunk_size[c];
                }
                ++n;
            }
            last_end = from + t->chunk_size[c];
        }
    *num_ranges = n;
    return n <= max_ranges ? SRM_OK : SRM_E_WORKSPACE_TOO_SMALL;
}
