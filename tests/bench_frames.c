/*
 * bench_frames.c - what a frame of a streaming viewer costs: from a held
 * state (every index part and the chunks a view chose with a share of the
 * file), 1 % more of the chunk bytes arrive for a view turned by 20
 * degrees. Times the selection (srm_decoder_plan, srm_select_ranges), the
 * feed of those ranges and srm_decoder_reconstruct, against a full rebuild
 * (reconstruct of the same state by a decoder brought to it by the same
 * steps that has not rebuilt before; the meshes are compared); median
 * of repeated runs, one core. The selection time from the held state is
 * the figure a client pays per frame before it fetches anything.
 *
 *   bench_frames [--reps N] [--held SHARE] FILE.srm ...
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "srmesh.h"
#include "vectors_common.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* steadier than wall time on a shared machine */
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return v[n / 2];
}

typedef struct bench {
    const uint8_t *file;
    size_t size;
    srm_info info;
    void *ws, *plan_ws;
    size_t ws_size, plan_ws_size;
    uint32_t *target;
    srm_range *ranges;
    uint32_t max_ranges;
    srm_decoder *dec;
} bench;

static void die(const char *what, srm_error e)
{
    fprintf(stderr, "bench_frames: %s: error %d\n", what, (int)e);
    exit(1);
}

static void view_at(srm_view *v, float degrees)
{
    const float a = degrees * 3.14159265f / 180.0f;
    memset(v, 0, sizeof *v);
    v->mode = SRM_MODE_VIEW_LIGHT;
    v->view[0] = sinf(a);
    v->view[1] = 0.3f;
    v->view[2] = cosf(a);
    v->light[0] = 1.0f;
    v->light[1] = 1.0f;
    v->light[2] = 1.0f;
    v->lambda = 0.5f;
}

/* Spends `budget` more bytes under the view (index parts as the plan asks
 * for them, then chunks). *select and *feed (may be NULL) get the time of
 * each. Returns the bytes taken. */
static uint64_t spend(bench *b, const srm_view *v, uint64_t budget, double *select, double *feed)
{
    uint64_t used = 0;
    double ts = 0, tf = 0;
    for (;;) {
        srm_plan plan;
        srm_tables t;
        uint32_t n = 0, i;
        srm_error e;
        double t0 = now(), t1;
        if ((e = srm_decoder_plan(b->dec, v, budget - used, b->plan_ws, b->plan_ws_size, b->target, &plan)) != SRM_OK)
            die("plan", e);
        if (plan.part_size) {
            ts += now() - t0;
            t1 = now();
            if ((e = srm_decoder_feed(b->dec, plan.part_offset, b->file + plan.part_offset, (size_t)plan.part_size)) !=
                SRM_OK)
                die("feed part", e);
            tf += now() - t1;
            used += plan.part_size;
            continue;
        }
        if ((e = srm_decoder_tables(b->dec, &t)) != SRM_OK) die("tables", e);
        if ((e = srm_select_ranges(&t, NULL, b->target, b->ranges, b->max_ranges, &n)) != SRM_OK) die("ranges", e);
        t1 = now();
        ts += t1 - t0;
        for (i = 0; i < n; ++i) {
            const srm_range *r = &b->ranges[i];
            if ((e = srm_decoder_feed(b->dec, r->offset, b->file + r->offset, (size_t)r->size)) != SRM_OK)
                die("feed chunks", e);
            used += r->size;
        }
        tf += now() - t1;
        break;
    }
    if (select) *select = ts;
    if (feed) *feed = tf;
    return used;
}

static void open_dec(bench *b)
{
    const srm_error e = srm_decoder_init(&b->dec, b->ws, b->ws_size, b->file, (size_t)b->info.head_size, b->info.levels);
    if (e != SRM_OK) die("init", e);
}

/* Every index part, then `share` of the file's chunk bytes for the view
 * at 0 degrees. */
static void held_state(bench *b, double share)
{
    srm_view v;
    srm_status st;
    open_dec(b);
    for (;;) {
        srm_error e;
        if (srm_decoder_status(b->dec, &st) != SRM_OK || st.next_part_size == 0) break;
        if ((e = srm_decoder_feed(b->dec, st.next_part_offset, b->file + st.next_part_offset,
                                  (size_t)st.next_part_size)) != SRM_OK)
            die("index", e);
    }
    view_at(&v, 0.0f);
    spend(b, &v, (uint64_t)(share * (double)(b->size - b->info.head_size)), NULL, NULL);
}

static void run(const char *path, int reps, double share)
{
    bench b;
    size_t size;
    uint8_t *file = read_all(path, &size);
    double *tsel = malloc(sizeof(double) * (size_t)reps), *tfeed = malloc(sizeof(double) * (size_t)reps);
    double *trec = malloc(sizeof(double) * (size_t)reps), *tfull = malloc(sizeof(double) * (size_t)reps);
    bench b2;
    srm_mesh m, m2;
    srm_status st;
    srm_view v;
    uint64_t chunk_bytes = 0, held_bytes;
    uint32_t s, chunks_before = 0, chunks_after = 0;
    int r;
    memset(&b, 0, sizeof b);
    if (!file || srm_read_header(file, size, &b.info) != SRM_OK) {
        fprintf(stderr, "bench_frames: cannot read %s\n", path);
        exit(1);
    }
    b.file = file;
    b.size = size;
    b.ws_size = srm_decoder_workspace_size(&b.info, b.info.levels);
    b.plan_ws_size = srm_plan_workspace_size(&b.info);
    b.max_ranges = b.info.num_segments * b.info.layers + 1;
    b.ws = malloc(b.ws_size);
    b.plan_ws = malloc(b.plan_ws_size);
    b.target = malloc(sizeof(uint32_t) * b.info.num_segments);
    b.ranges = malloc(sizeof(srm_range) * b.max_ranges);
    b2 = b;
    b2.ws = malloc(b.ws_size);
    if (!b.ws || !b.plan_ws || !b.target || !b.ranges || !b2.ws || !tsel || !tfeed || !trec || !tfull) abort();
    held_state(&b, share);
    srm_decoder_status(b.dec, &st);
    held_bytes = st.bytes_held;
    chunks_before = st.chunks_held;
    /* All chunk bytes of the file, as the index gives them. */
    for (s = 0; s < b.info.num_segments; ++s) {
        srm_segment_info si;
        if (srm_decoder_segment(b.dec, s, &si) != SRM_OK) abort();
        chunk_bytes += si.bytes;
    }
    for (r = 0; r < reps; ++r) {
        double t0;
        held_state(&b, share);
        if (srm_decoder_reconstruct(b.dec, &m) != SRM_OK) abort(); /* the frame before */
        view_at(&v, 20.0f);
        spend(&b, &v, chunk_bytes / 100, &tsel[r], &tfeed[r]);
        t0 = now();
        if (srm_decoder_reconstruct(b.dec, &m) != SRM_OK) abort();
        trec[r] = now() - t0;
        srm_decoder_status(b.dec, &st);
        chunks_after = st.chunks_held;
        /* The full rebuild of that state: a second decoder brought to it
         * by the same steps, which has not rebuilt before. */
        held_state(&b2, share);
        spend(&b2, &v, chunk_bytes / 100, NULL, NULL);
        t0 = now();
        if (srm_decoder_reconstruct(b2.dec, &m2) != SRM_OK) abort();
        tfull[r] = now() - t0;
        if (m2.num_vertices != m.num_vertices ||
            memcmp(m2.grid_positions, m.grid_positions, 12 * (size_t)m.num_vertices) != 0) {
            fprintf(stderr, "bench_frames: %s: the frame's mesh is not the full rebuild's\n", path);
            exit(1);
        }
    }
    {
        const double sel = median(tsel, reps), fe = median(tfeed, reps), rec = median(trec, reps);
        const double full = median(tfull, reps), frame = sel + fe + rec;
        printf("%-28s %6u %5u %7u %6.1f%% %6u %7.3f %7.3f %8.3f %8.3f %8.3f %6.3f %6.3f\n", path, b.info.num_trees,
               b.info.num_segments, m.num_vertices, 100.0 * (double)held_bytes / (double)size,
               chunks_after - chunks_before, sel * 1e3, fe * 1e3, rec * 1e3, frame * 1e3, full * 1e3, rec / full,
               frame / full);
    }
    free(b.ws);
    free(b.plan_ws);
    free(b.target);
    free(b.ranges);
    free(b2.ws);
    free(tsel);
    free(tfeed);
    free(trec);
    free(tfull);
    free(file);
}

int main(int argc, char **argv)
{
    int reps = 9, i;
    double share = 0.3;
    printf("a frame from a held state (every index part, a view's choice of %s of the chunk bytes): 1 %% more of\n"
           "the chunk bytes for a view turned 20 degrees; select = plan + ranges, feed, reconstruct, against a\n"
           "full rebuild of that state; median of runs, one core, process CPU time; ms\n\n", "a share");
    printf("%-28s %6s %5s %7s %7s %6s %7s %7s %8s %8s %8s %6s %6s\n", "container", "trees", "segs", "verts", "held",
           "+chunks", "select", "feed", "rebuild", "frame", "full", "reb/f", "frm/f");
    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--reps") && i + 1 < argc) reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--held") && i + 1 < argc) share = atof(argv[++i]);
        else run(argv[i], reps > 0 ? reps : 1, share);
    }
    return 0;
}
