/*
 * bench_select.c - time of choosing chunks (weights for a view and a light,
 * then greedy allocation, then the byte ranges of the choice) on synthetic
 * tables of 1k, 10k and 100k segments and on real containers given as
 * arguments; median of repeated runs, with the share of a 60 Hz frame
 * (16.7 ms). The synthetic tables are laid out as a version-2 container
 * lays out its chunks: layer by layer, each layer's chunks segment by
 * segment after its index part, segment s's entries from s * layers.
 *
 *   bench_select [FILE.srm ...]
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "srmesh.h"
#include "vectors_common.h"

#define REPS 15

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static unsigned g_seed = 7;
static float frand(void)
{
    g_seed = g_seed * 1103515245u + 12345u;
    return (float)((g_seed >> 8) & 0xFFFF) / 65535.0f;
}

/* Times weights + select at a budget of `share` of all chunk bytes, then
 * the byte ranges of the choice. */
static void run(const char *name, const srm_tables *t, double share)
{
    const uint32_t segs = t->num_segments ? t->num_segments : 1;
    const uint32_t max_ranges = t->num_chunks ? t->num_chunks : 1; /* at most one a chunk */
    const size_t wsize = srm_select_workspace_size(t->num_segments, t->num_chunks);
    float *w = (float *)malloc(sizeof(float) * segs);
    uint32_t *target = (uint32_t *)malloc(sizeof(uint32_t) * segs);
    srm_range *ranges = (srm_range *)malloc(sizeof(srm_range) * max_ranges);
    void *ws = malloc(wsize);
    double tw[REPS], ts[REPS], tr[REPS], all = 0;
    uint64_t spent = 0;
    uint32_t j, k, nr = 0;
    int r;
    srm_view v;
    if (!w || !target || !ranges || !ws) abort();
    memset(&v, 0, sizeof v);
    v.mode = SRM_MODE_VIEW_LIGHT;
    v.view[0] = 0.3f; v.view[1] = 0.2f; v.view[2] = 1.0f;
    v.light[0] = 1.0f; v.light[1] = 1.0f; v.light[2] = 1.0f;
    v.lambda = 0.5f;
    /* The known chunks only: a decoder's tables have entries for every layer,
     * but those of index parts it does not hold yet mean nothing. */
    for (k = 0; k < t->num_segments; ++k)
        for (j = 0; j < t->seg_chunks[k]; ++j) all += t->chunk_size[t->seg_first[k] + j];
    for (r = 0; r < REPS; ++r) {
        const double t0 = now();
        double t1, t2;
        if (srm_weights(t, &v, w) != SRM_OK) abort();
        t1 = now();
        if (srm_select(t, w, NULL, (uint64_t)(share * all), ws, wsize, target, &spent) != SRM_OK) abort();
        t2 = now();
        if (srm_select_ranges(t, NULL, target, ranges, max_ranges, &nr) != SRM_OK) abort();
        tw[r] = t1 - t0;
        ts[r] = t2 - t1;
        tr[r] = now() - t2;
    }
    qsort(tw, REPS, sizeof *tw, cmp);
    qsort(ts, REPS, sizeof *ts, cmp);
    qsort(tr, REPS, sizeof *tr, cmp);
    printf("%-28s %6.0f%% %8u %9u %9.3f %9.3f %9.3f %9.3f %7.1f%% %8.1f %8u\n", name, 100 * share,
           t->num_segments, t->num_chunks, tw[REPS / 2] * 1e3, ts[REPS / 2] * 1e3, tr[REPS / 2] * 1e3,
           (tw[REPS / 2] + ts[REPS / 2] + tr[REPS / 2]) * 1e3,
           100 * (tw[REPS / 2] + ts[REPS / 2] + tr[REPS / 2]) / 0.0167, (double)wsize / 1024.0, nr);
    free(w);
    free(target);
    free(ranges);
    free(ws);
}

/* `segs` segments of `layers` chunks each; segment s's entries from
 * s * layers. File offsets layer-major: layer j's index part (a few dozen
 * bytes, as the real ones), then chunk j of segment 0, 1, ... */
static void synthetic(uint32_t segs)
{
    const uint32_t layers = 10, chunks = segs * layers;
    uint32_t *n = malloc(4 * (size_t)segs), *first = malloc(4 * (size_t)segs);
    uint32_t *size = malloc(4 * (size_t)chunks), *off = malloc(4 * (size_t)chunks), k, j, o = 4096;
    float *g0 = malloc(4 * (size_t)segs), *g = malloc(4 * (size_t)chunks), *normal = malloc(12 * (size_t)segs);
    float *c = malloc(4 * (size_t)segs);
    srm_tables t;
    char name[64];
    if (!n || !first || !size || !off || !g0 || !g || !normal || !c) abort();
    for (k = 0; k < segs; ++k) {
        const uint32_t at = k * layers;
        float gg = 1000.0f * frand() + 1.0f, len;
        n[k] = layers;
        first[k] = at;
        g0[k] = gg;
        for (j = 0; j < layers; ++j) {
            size[at + j] = 8 + (uint32_t)(56 * frand());
            gg *= 0.2f + 0.6f * frand();
            g[at + j] = j + 1 == layers ? 0.0f : gg;
        }
        normal[3 * k] = frand() - 0.5f;
        normal[3 * k + 1] = frand() - 0.5f;
        normal[3 * k + 2] = frand() - 0.5f;
        len = sqrtf(normal[3 * k] * normal[3 * k] + normal[3 * k + 1] * normal[3 * k + 1] + normal[3 * k + 2] * normal[3 * k + 2]);
        normal[3 * k] /= len;
        normal[3 * k + 1] /= len;
        normal[3 * k + 2] /= len;
        c[k] = 0.43f;
    }
    for (j = 0; j < layers; ++j) {
        if (j > 0) o += 16 + segs / 8; /* index part j */
        for (k = 0; k < segs; ++k) {
            off[k * layers + j] = o;
            o += size[k * layers + j];
        }
    }
    memset(&t, 0, sizeof t);
    t.num_segments = segs;
    t.num_chunks = chunks;
    t.seg_chunks = n;
    t.seg_first = first;
    t.seg_g0 = g0;
    t.seg_normal = normal;
    t.seg_c = c;
    t.chunk_size = size;
    t.chunk_offset = off;
    t.chunk_g = g;
    snprintf(name, sizeof name, "synthetic, %u layers", layers);
    run(name, &t, 0.0);
    run(name, &t, 0.01);
    run(name, &t, 0.1);
    free(n); free(first); free(size); free(off); free(g0); free(g); free(normal); free(c);
}

int main(int argc, char **argv)
{
    int i;
    printf("weights (view + light) and selection for a budget of a share of all chunk bytes\n"
           "(a client streaming runs it each frame with what arrives in a frame: a small share);\n"
           "median of %d runs, one core\n\n", REPS);
    printf("%-28s %7s %8s %9s %9s %9s %9s %9s %8s %8s %8s\n", "tables", "budget", "segments", "chunks", "weights",
           "select", "ranges", "total ms", "frame", "ws KiB", "ranges");
    synthetic(1000);
    synthetic(10000);
    synthetic(100000);
    for (i = 1; i < argc; ++i) {
        size_t size;
        uint8_t *data = read_all(argv[i], &size);
        srm_info info;
        srm_decoder *dec;
        srm_tables t;
        void *ws;
        size_t n;
        if (!data || srm_read_header(data, size, &info) != SRM_OK) {
            fprintf(stderr, "bench_select: cannot read %s\n", argv[i]);
            return 1;
        }
        n = srm_decoder_workspace_size(&info, 0);
        ws = malloc(n);
        if (srm_decoder_init(&dec, ws, n, data, size, 0) != SRM_OK) {
            fprintf(stderr, "bench_select: cannot open %s\n", argv[i]);
            return 1;
        }
        /* Every index part, no chunk: the tables of a client that knows
         * the whole file and holds none of it. */
        for (;;) {
            srm_status st;
            if (srm_decoder_status(dec, &st) != SRM_OK) return 1;
            if (st.next_part_size == 0) break;
            if (st.next_part_offset + st.next_part_size > size ||
                srm_decoder_feed(dec, st.next_part_offset, data + st.next_part_offset, (size_t)st.next_part_size) !=
                    SRM_OK) {
                fprintf(stderr, "bench_select: cannot read the index of %s\n", argv[i]);
                return 1;
            }
        }
        if (srm_decoder_tables(dec, &t) != SRM_OK) return 1;
        run(argv[i], &t, 0.01);
        run(argv[i], &t, 0.1);
        free(ws);
        free(data);
    }
    printf("\n(frame: share of 16.7 ms; ws: srm_select workspace; ranges: srm_select_ranges time, then count)\n");
    return 0;
}
