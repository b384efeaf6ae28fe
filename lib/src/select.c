/*
 * select.c - choosing chunks for a byte budget (spec/container.md, section 9;
 * not normative: any choice of chunks decodes).
 *
 * Each tree offers the lower convex hull of its points (R(r), F_k G_k(r)) for
 * r from the chunks held to all its chunks, R counted from the held point.
 * A max-heap holds every tree's next hull segment, keyed by its distortion
 * drop per byte; the best segment is taken while it fits. When the best no
 * longer fits, its tree's hull is rebuilt over the points that still fit.
 * O((trees + chunks) log trees) for a first choice.
 */
#include <string.h>

#include "arena.h"

typedef struct heap_item {
    float key; /* weighted distortion drop per byte of the next segment */
    uint32_t tree;
} heap_item;

typedef struct hull_pt {
    uint32_t r;     /* chunks decoded */
    uint32_t bytes; /* bytes from the tree's starting point */
    float g;        /* G_k(r) */
} hull_pt;

typedef struct selector {
    const srm_tables *t;
    hull_pt *pts;      /* all hulls, tree after tree */
    uint32_t *at;      /* per tree: its hull's first point in pts */
    uint32_t *len;     /* per tree: points in its hull */
    uint32_t *next;    /* per tree: index of the hull point reached next */
    heap_item *heap;
    uint32_t heap_size;
} selector;

size_t srm_select_workspace_size(uint32_t num_trees, uint32_t num_chunks)
{
    size_t w = srm_ws_array((size_t)num_chunks + num_trees, sizeof(hull_pt));
    w = srm_ws_add(w, srm_ws_array((size_t)num_trees * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(num_trees, sizeof(heap_item)));
    return srm_ws_add(w, SRM_ALIGN);
}

/* Lower hull (monotone chain) of the points from..to of tree k, keeping only
 * segments that lower G. */
static void build_hull(selector *s, uint32_t k, uint32_t from, uint32_t to)
{
    hull_pt *h = s->pts + s->at[k];
    uint32_t n = 0, r;
    uint32_t bytes = 0;
    for (r = from; r <= to; ++r) {
        hull_pt p;
        if (r > from) bytes += s->t->chunk_size[s->t->tree_first[k] + r - 1];
        p.r = r;
        p.bytes = bytes;
        p.g = r ? s->t->chunk_g[s->t->tree_first[k] + r - 1] : s->t->tree_g0[k];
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
}

static float segment_key(const selector *s, uint32_t k, const float *weights)
{
    const hull_pt *h = s->pts + s->at[k];
    const uint32_t i = s->next[k];
    const float drop = (h[i - 1].g - h[i].g) / (float)(h[i].bytes - h[i - 1].bytes);
    return weights ? weights[k] * drop : drop;
}

static void heap_push(selector *s, uint32_t tree, float key)
{
    uint32_t i = s->heap_size++;
    while (i > 0) {
        const uint32_t p = (i - 1) / 2;
        if (s->heap[p].key >= key) break;
        s->heap[i] = s->heap[p];
        i = p;
    }
    s->heap[i].key = key;
    s->heap[i].tree = tree;
}

static uint32_t heap_pop(selector *s)
{
    const heap_item top = s->heap[0], last = s->heap[--s->heap_size];
    uint32_t i = 0;
    for (;;) {
        uint32_t c = 2 * i + 1;
        if (c >= s->heap_size) break;
        if (c + 1 < s->heap_size && s->heap[c + 1].key > s->heap[c].key) ++c;
        if (s->heap[c].key <= last.key) break;
        s->heap[i] = s->heap[c];
        i = c;
    }
    if (s->heap_size) s->heap[i] = last;
    return top.tree;
}

/* The tables must be self-consistent before any index becomes a pointer. */
static srm_error check_tables(const srm_tables *t)
{
    uint32_t k, first = 0;
    if (!t || !t->tree_chunks || !t->tree_first || !t->tree_g0 || !t->tree_offset || !t->chunk_size ||
        !t->chunk_g)
        return SRM_E_INVALID_ARGUMENT;
    for (k = 0; k < t->num_trees; ++k) {
        if (t->tree_first[k] != first || t->tree_chunks[k] > t->num_chunks - first) return SRM_E_INVALID_ARGUMENT;
        first += t->tree_chunks[k];
    }
    return first == t->num_chunks ? SRM_OK : SRM_E_INVALID_ARGUMENT;
}

static uint32_t held_of(const srm_tables *t, const uint32_t *held, uint32_t k)
{
    return held ? held[k] : t->tree_held ? t->tree_held[k] : 0;
}

srm_error srm_select(const srm_tables *t, const float *weights, const uint32_t *held, uint64_t budget,
                     void *workspace, size_t workspace_size, uint32_t *target, uint64_t *spent)
{
    srm_arena ws;
    selector s;
    uint32_t k, at = 0;
    uint64_t used = 0;
    srm_error e;
    if (!target) return SRM_E_INVALID_ARGUMENT;
    if ((e = check_tables(t)) != SRM_OK) return e;
    if (workspace_size < srm_select_workspace_size(t->num_trees, t->num_chunks)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    memset(&s, 0, sizeof s);
    s.t = t;
    s.pts = (hull_pt *)srm_arena_alloc(&ws, ((size_t)t->num_chunks + t->num_trees) * sizeof(hull_pt));
    s.at = (uint32_t *)srm_arena_alloc(&ws, (size_t)t->num_trees * 3u * sizeof(uint32_t));
    s.heap = (heap_item *)srm_arena_alloc(&ws, (size_t)t->num_trees * sizeof(heap_item));
    if (!s.pts || !s.at || !s.heap) return SRM_E_WORKSPACE_TOO_SMALL;
    s.len = s.at + t->num_trees;
    s.next = s.len + t->num_trees;
    for (k = 0; k < t->num_trees; ++k) {
        const uint32_t h = held_of(t, held, k);
        if (h > t->tree_chunks[k]) return SRM_E_INVALID_ARGUMENT;
        if (weights && !(weights[k] >= 0.0f && weights[k] <= 3.4e38f)) return SRM_E_INVALID_ARGUMENT;
        target[k] = h;
        s.at[k] = at;
        at += t->tree_chunks[k] + 1; /* a hull has at most the tree's points */
    }
    for (k = 0; k < t->num_trees; ++k) {
        if (target[k] == t->tree_chunks[k] || (weights && weights[k] == 0.0f)) continue;
        build_hull(&s, k, target[k], t->tree_chunks[k]);
        if (s.len[k] >= 2) heap_push(&s, k, segment_key(&s, k, weights));
    }
    while (s.heap_size) {
        const uint32_t tr = heap_pop(&s), i = s.next[tr];
        const hull_pt *h = s.pts + s.at[tr];
        const uint64_t cost = h[i].bytes - h[i - 1].bytes;
        if (cost <= budget - used) {
            used += cost;
            target[tr] = h[i].r;
            if (++s.next[tr] < s.len[tr]) heap_push(&s, tr, segment_key(&s, tr, weights));
        } else {
            /* Rebuild over the points still within the budget, if any. */
            const uint32_t *size = t->chunk_size + t->tree_first[tr];
            uint32_t last = target[tr];
            uint64_t bytes = 0;
            while (last < t->tree_chunks[tr] && bytes + size[last] <= budget - used) bytes += size[last++];
            if (last == target[tr]) continue;
            build_hull(&s, tr, target[tr], last);
            if (s.len[tr] >= 2) heap_push(&s, tr, segment_key(&s, tr, weights));
        }
    }
    if (spent) *spent = used;
    return SRM_OK;
}

srm_error srm_select_ranges(const srm_tables *t, const uint32_t *held, const uint32_t *target,
                            srm_range *ranges, uint32_t max_ranges, uint32_t *num_ranges)
{
    uint32_t k, n = 0;
    uint64_t last_end = 0;
    srm_error e;
    if (!target || !num_ranges || (max_ranges && !ranges)) return SRM_E_INVALID_ARGUMENT;
    if ((e = check_tables(t)) != SRM_OK) return e;
    for (k = 0; k < t->num_trees; ++k) {
        const uint32_t h = held_of(t, held, k);
        const uint32_t *size = t->chunk_size + t->tree_first[k];
        uint64_t from = t->streams_offset + t->tree_offset[k], to;
        uint32_t j;
        if (target[k] > t->tree_chunks[k] || target[k] < h) return SRM_E_INVALID_ARGUMENT;
        if (target[k] == h) continue;
        for (j = 0; j < h; ++j) from += size[j];
        to = from;
        for (j = h; j < target[k]; ++j) to += size[j];
        if (n > 0 && last_end == from) { /* adjacent: one request */
            if (n <= max_ranges) ranges[n - 1].size += to - from;
        } else {
            if (n < max_ranges) {
                ranges[n].offset = from;
                ranges[n].size = to - from;
            }
            ++n;
        }
        last_end = to;
    }
    *num_ranges = n;
    return n <= max_ranges ? SRM_OK : SRM_E_WORKSPACE_TOO_SMALL;
}
