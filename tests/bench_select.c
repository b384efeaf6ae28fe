/*
 * bench_select.c - time of choosing chunks (weights for a view and a light,
 * then greedy allocation) on synthetic tables of 1k, 10k and 100k trees and
 * on real containers given as arguments; median of repeated runs, with the
 * share of a 60 Hz frame (16.7 ms).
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

/* Times weights + select at a budget of `share` of all chunk bytes. */
static void run(const char *name, const srm_tables *t, double share)
{
    float *w = (float *)malloc(sizeof(float) * (t->num_trees ? t->num_trees : 1));
    uint32_t *target = (uint32_t *)malloc(sizeof(uint32_t) * (t->num_trees ? t->num_trees : 1));
    const size_t wsize = srm_select_workspace_size(t->num_trees, t->num_chunks);
    void *ws = malloc(wsize);
    double tw[REPS], ts[REPS], all = 0;
    uint64_t spent = 0;
    uint32_t j;
    int r;
    srm_view v;
    memset(&v, 0, sizeof v);
    v.mode = SRM_MODE_VIEW_LIGHT;
    v.view[0] = 0.3f; v.view[1] = 0.2f; v.view[2] = 1.0f;
    v.light[0] = 1.0f; v.light[1] = 1.0f; v.light[2] = 1.0f;
    v.lambda = 0.5f;
    for (j = 0; j < t->num_chunks; ++j) all += t->chunk_size[j];
    for (r = 0; r < REPS; ++r) {
        double t0 = now(), t1;
        if (srm_weights(t, &v, w) != SRM_OK) abort();
        t1 = now();
        if (srm_select(t, w, NULL, (uint64_t)(share * all), ws, wsize, target, &spent) != SRM_OK) abort();
        tw[r] = t1 - t0;
        ts[r] = now() - t1;
    }
    qsort(tw, REPS, sizeof *tw, cmp);
    qsort(ts, REPS, sizeof *ts, cmp);
    printf("%-28s %6.0f%% %8u %9u %9.3f %9.3f %9.3f %7.1f%% %8.1f\n", name, 100 * share, t->num_trees, t->num_chunks, tw[REPS / 2] * 1e3,
           ts[REPS / 2] * 1e3, (tw[REPS / 2] + ts[REPS / 2]) * 1e3, 100 * (tw[REPS / 2] + ts[REPS / 2]) / 0.0167,
           (double)wsize / 1024.0);
    free(w);
    free(target);
    free(ws);
}

static void synthetic(uint32_t trees)
{
    const uint32_t per = 10, chunks = trees * per;
    uint32_t *n = malloc(4 * (size_t)trees), *first = malloc(4 * (size_t)trees), *off = malloc(4 * (size_t)trees);
    uint32_t *size = malloc(4 * (size_t)chunks), k, j, at = 0, o = 0;
    float *g0 = malloc(4 * (size_t)trees), *g = malloc(4 * (size_t)chunks), *normal = malloc(12 * (size_t)trees);
    float *c = malloc(4 * (size_t)trees);
    srm_tables t;
    char name[64];
    for (k = 0; k < trees; ++k) {
        float gg = 1000.0f * frand() + 1.0f, len;
        n[k] = per;
        first[k] = at;
        off[k] = o;
        g0[k] = gg;
        for (j = 0; j < per; ++j, ++at) {
            size[at] = 8 + (uint32_t)(56 * frand());
            o += size[at];
            gg *= 0.2f + 0.6f * frand();
            g[at] = j + 1 == per ? 0.0f : gg;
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
    memset(&t, 0, sizeof t);
    t.num_trees = trees;
    t.num_chunks = chunks;
    t.tree_chunks = n;
    t.tree_first = first;
    t.tree_g0 = g0;
    t.tree_normal = normal;
    t.tree_c = c;
    t.tree_offset = off;
    t.chunk_size = size;
    t.chunk_g = g;
    snprintf(name, sizeof name, "synthetic, 10 chunks a tree");
    run(name, &t, 0.0);
    run(name, &t, 0.01);
    run(name, &t, 0.1);
    free(n); free(first); free(off); free(size); free(g0); free(g); free(normal); free(c);
}

int main(int argc, char **argv)
{
    int i;
    printf("weights (view + light) and selection for a budget of a share of all chunk bytes\n"
           "(a client streaming runs it each frame with what arrives in a frame: a small share);\n"
           "median of %d runs, one core\n\n", REPS);
    printf("%-28s %7s %8s %9s %9s %9s %9s %8s %8s\n", "tables", "budget", "trees", "chunks", "weights", "select",
           "total ms", "frame", "ws KiB");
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
        if (srm_decoder_init(&dec, ws, n, data, size, 0) != SRM_OK || srm_decoder_tables(dec, &t) != SRM_OK) {
            fprintf(stderr, "bench_select: cannot open %s\n", argv[i]);
            return 1;
        }
        run(argv[i], &t, 0.01);
        run(argv[i], &t, 0.1);
        free(ws);
        free(data);
    }
    printf("\n(frame: share of 16.7 ms; ws: srm_select workspace)\n");
    return 0;
}
