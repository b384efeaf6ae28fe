/*
 * stream.c - an srmesh client that fetches a container by HTTP Range
 * requests (libcurl) and rebuilds the mesh, the way a device embeds the
 * decoder: one static arena, sized by the library's workspace queries, and
 * no malloc on the decoding path (libcurl allocates for itself).
 *
 *   stream URL --budget BYTES [--view X,Y,Z | --camera EX,EY,EZ,TX,TY,TZ]
 *          [--light X,Y,Z] [--mode M] [--frames N] -o OUT.obj
 *
 * The fetch loop:
 *   1. bytes 0..SRM_HEADER_MAX-1: the header, which gives the head's size,
 *      the file's size and everything the workspaces depend on;
 *   2. the rest of the head (base mesh, index part 0), then srm_decoder_init;
 *   3. srm_decoder_plan for the budget left and the view: either the next
 *      index part (fetch it, feed it, take its size off the budget, plan
 *      again) or a choice of chunks, whose byte ranges srm_select_ranges
 *      gives, adjacent chunks merged;
 *   4. one Range request per range, each fed as it arrives;
 *   5. srm_decoder_reconstruct.
 * That is the choice `srmesh decode FILE --budget BYTES` makes for the same
 * options, so both rebuild the same mesh and write the same OBJ text.
 *
 * Every response after the first carries If-Range with the first one's
 * ETag (or Last-Modified), and every ETag and file size is compared with
 * the first: bytes of two versions of a file are never mixed.
 */
#define _POSIX_C_SOURCE 199309L

#include <curl/curl.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "srmesh.h"

/* ---- the arena ----------------------------------------------------------- */

/* Everything the decoder and the selection use lives here: the decoder's
 * workspace, the plan's, the per-segment arrays, and a scratch area for the
 * bytes of one request at a time (the decoder keeps no pointer to them). */
#ifndef STREAM_ARENA_BYTES
#define STREAM_ARENA_BYTES (64u << 20)
#endif
static unsigned char arena[STREAM_ARENA_BYTES];
static size_t arena_used;

static void *carve(size_t size)
{
    const size_t at = (arena_used + 15u) & ~(size_t)15u;
    if (at > sizeof arena || sizeof arena - at < size) return NULL;
    arena_used = at + size;
    return arena + at;
}

/* The rest of the arena, for one response at a time. */
static unsigned char *scratch(size_t *size)
{
    const size_t at = (arena_used + 15u) & ~(size_t)15u;
    *size = at < sizeof arena ? sizeof arena - at : 0;
    return arena + at;
}

/* ---- messages -------------------------------------------------------------- */

static void fail(const char *fmt, ...)
{
    va_list ap;
    fputs("stream: ", stderr);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* ---- HTTP ---------------------------------------------------------------- */

typedef struct http {
    CURL *curl;
    const char *url;
    char validator[256];     /* the first response's ETag or Last-Modified */
    int validator_is_etag;
    char etag[256];          /* the first response's ETag ("" if none) */
    uint64_t total;          /* the file's size from the first Content-Range */
    uint64_t fetched;        /* body bytes taken, every request */
    unsigned requests;
    double ms;               /* time spent in requests */
    char curl_error[CURL_ERROR_SIZE];
} http;

/* One request's response, as the callbacks see it. */
typedef struct response {
    unsigned char *dst;
    uint64_t want, got;
    long status;
    int refused;             /* the write callback stopped the transfer */
    char etag[256];
    char last_modified[128];
    char content_range[128];
} response;

static int header_is(const char *line, size_t n, const char *name, const char **value, size_t *len)
{
    const size_t k = strlen(name);
    size_t i;
    if (n <= k || line[k] != ':') return 0;
    for (i = 0; i < k; ++i) {
        char c = line[i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != name[i]) return 0;
    }
    *value = line + k + 1;
    *len = n - k - 1;
    while (*len && (**value == ' ' || **value == '\t')) ++*value, --*len;
    while (*len && ((*value)[*len - 1] == '\r' || (*value)[*len - 1] == '\n' || (*value)[*len - 1] == ' '))
        --*len;
    return 1;
}

static void copy_field(char *dst, size_t cap, const char *src, size_t len)
{
    if (len >= cap) len = cap - 1;
    memcpy(dst, src, len);
    dst[len] = '\0';
}

static size_t on_header(char *line, size_t size, size_t count, void *user)
{
    response *r = (response *)user;
    const size_t n = size * count;
    const char *v;
    size_t len;
    if (n >= 5 && memcmp(line, "HTTP/", 5) == 0) {
        /* A new response (after a redirect or a 100 Continue): start over. */
        const char *sp = memchr(line, ' ', n);
        r->status = sp ? strtol(sp + 1, NULL, 10) : 0;
        r->etag[0] = r->last_modified[0] = r->content_range[0] = '\0';
    } else if (header_is(line, n, "etag", &v, &len)) {
        copy_field(r->etag, sizeof r->etag, v, len);
    } else if (header_is(line, n, "last-modified", &v, &len)) {
        copy_field(r->last_modified, sizeof r->last_modified, v, len);
    } else if (header_is(line, n, "content-range", &v, &len)) {
        copy_field(r->content_range, sizeof r->content_range, v, len);
    }
    return n;
}

static size_t on_body(char *data, size_t size, size_t count, void *user)
{
    response *r = (response *)user;
    const size_t n = size * count;
    /* Anything but a partial response is a whole file, or an error page:
     * none of its bytes are wanted. */
    if (r->status != 206 || n > r->want - r->got) {
        r->refused = 1;
        return 0;
    }
    memcpy(r->dst + r->got, data, n);
    r->got += n;
    return n;
}

static int parse_content_range(const char *s, uint64_t *first, uint64_t *last, uint64_t *total)
{
    char *end;
    if (strncmp(s, "bytes ", 6) != 0) return 0;
    s += 6;
    *first = strtoull(s, &end, 10);
    if (end == s || *end != '-') return 0;
    s = end + 1;
    *last = strtoull(s, &end, 10);
    if (end == s || *end != '/') return 0;
    s = end + 1;
    if (*s == '*') {
        *total = 0;
        return 1;
    }
    *total = strtoull(s, &end, 10);
    return end != s && *end == '\0';
}

/* Bytes [offset, offset + size) of the file into dst. Returns the bytes
 * received (fewer than size only when `short_ok` and the file ends first),
 * or -1 after saying what went wrong. */
static long long http_get(http *h, uint64_t offset, uint64_t size, unsigned char *dst, int short_ok,
                          const char *what)
{
    char range[64];
    char if_range[300];
    struct curl_slist *headers = NULL;
    response r;
    CURLcode rc;
    uint64_t first = 0, last = 0, total = 0;
    const double t0 = now_ms();

    memset(&r, 0, sizeof r);
    r.dst = dst;
    r.want = size;
    sprintf(range, "%llu-%llu", (unsigned long long)offset, (unsigned long long)(offset + size - 1));
    if (h->validator[0]) {
        sprintf(if_range, "If-Range: %s", h->validator);
        headers = curl_slist_append(NULL, if_range);
        if (!headers) {
            fail("out of memory for a request header");
            return -1;
        }
    }
    curl_easy_setopt(h->curl, CURLOPT_RANGE, range);
    curl_easy_setopt(h->curl, CURLOPT_HTTPHEADER, headers);
    curl_easy_setopt(h->curl, CURLOPT_HEADERDATA, &r);
    curl_easy_setopt(h->curl, CURLOPT_WRITEDATA, &r);
    h->curl_error[0] = '\0';
    rc = curl_easy_perform(h->curl);
    curl_easy_setopt(h->curl, CURLOPT_HTTPHEADER, NULL);
    curl_slist_free_all(headers);
    h->ms += now_ms() - t0;
    ++h->requests;
    h->fetched += r.got;

    if (rc != CURLE_OK && !r.refused && r.status == 0) {
        fail("cannot reach %s: %s", h->url, h->curl_error[0] ? h->curl_error : curl_easy_strerror(rc));
        return -1;
    }
    if (r.status == 200) {
        curl_off_t length = -1;
        curl_easy_getinfo(h->curl, CURLINFO_CONTENT_LENGTH_DOWNLOAD_T, &length);
        if (h->requests == 1 && length == 0)
            fail("%s is empty (0 bytes on the server): not an srmesh container", h->url);
        else if (h->validator[0])
            fail("%s changed on the server: it answered the request for %s (bytes %s) with the whole file "
                 "(200), so the %s '%s' of the first response no longer matches; the bytes held belong to "
                 "the old file and are not mixed with the new one",
                 h->url, what, range, h->validator_is_etag ? "ETag" : "Last-Modified", h->validator);
        else
            fail("%s: the server ignores Range requests: it answered the request for bytes %s with the "
                 "whole file (200) instead of 206 Partial Content; this client needs a server that "
                 "honours Range (or a download of the whole file, decoded front to back)",
                 h->url, range);
        return -1;
    }
    if (r.status == 416) {
        fail("%s: the server has no bytes %s (416 Range Not Satisfiable) for %s: the file is shorter than "
             "the container needs",
             h->url, range, what);
        return -1;
    }
    if (r.status != 206) {
        fail("%s: the server answered %ld to the request for %s (bytes %s), not 206 Partial Content", h->url,
             r.status, what, range);
        return -1;
    }
    if (r.refused) {
        fail("%s: the server sent more bytes than the %llu asked for %s (bytes %s)", h->url,
             (unsigned long long)size, what, range);
        return -1;
    }
    if (!r.content_range[0] || !parse_content_range(r.content_range, &first, &last, &total) ||
        first != offset || last < first || last > offset + size - 1 ||
        (last != offset + size - 1 && !(short_ok && total && last + 1 == total))) {
        fail("%s: the server's Content-Range '%s' is not the bytes %s asked for %s", h->url, r.content_range,
             range, what);
        return -1;
    }
    size = last - first + 1; /* less than asked only where the file ends (short_ok) */
    /* The same file as before: its ETag and its size. */
    if (h->requests > 1) {
        if (h->etag[0] && strcmp(r.etag, h->etag) != 0) {
            fail("%s changed on the server: its ETag was %s, the response for %s carries %s; the bytes held "
                 "belong to the old file and are not mixed with the new one",
                 h->url, h->etag, what, r.etag[0] ? r.etag : "none");
            return -1;
        }
        if (total && h->total && total != h->total) {
            fail("%s changed on the server: it was %llu bytes, the response for %s says %llu", h->url,
                 (unsigned long long)h->total, what, (unsigned long long)total);
            return -1;
        }
    } else {
        h->total = total;
        copy_field(h->etag, sizeof h->etag, r.etag, strlen(r.etag));
        /* If-Range takes a strong ETag, or a date. */
        if (r.etag[0] && strncmp(r.etag, "W/", 2) != 0) {
            copy_field(h->validator, sizeof h->validator, r.etag, strlen(r.etag));
            h->validator_is_etag = 1;
        } else if (r.last_modified[0]) {
            copy_field(h->validator, sizeof h->validator, r.last_modified, strlen(r.last_modified));
        }
    }
    if (rc != CURLE_OK || r.got < size) {
        fail("%s: short response for %s: %llu of the %llu bytes %s (%s)", h->url, what,
             (unsigned long long)r.got, (unsigned long long)size, range,
             rc != CURLE_OK ? (h->curl_error[0] ? h->curl_error : curl_easy_strerror(rc))
                            : "the server sent fewer bytes");
        return -1;
    }
    return (long long)r.got;
}

/* ---- options ------------------------------------------------------------- */

static const char help[] =
    "usage: stream URL --budget BYTES [options] [-o OUT.obj]\n"
    "\n"
    "Fetches an srmesh container by HTTP Range requests and rebuilds the mesh\n"
    "from what a byte budget buys for a view and a light: the header, the head\n"
    "(header, base mesh, index part 0), the index parts the plan asks for, and\n"
    "the chunk ranges it chooses, one request each, adjacent chunks merged.\n"
    "It fetches no byte it does not feed to the decoder and no more than the\n"
    "budget in all. The mesh is the one 'srmesh decode FILE --budget BYTES'\n"
    "rebuilds with the same options, and the OBJ text the same.\n"
    "\n"
    "options:\n"
    "  --budget BYTES   total bytes to fetch, head included (default: the whole file)\n"
    "  -o FILE          write the mesh as OBJ\n"
    "  --level L        rebuild at level L (default: the finest)\n"
    "  --frames N       move the view N steps around the object (about the up axis),\n"
    "                   refining at each step with a further N-th of the budget;\n"
    "                   prints per frame the bytes fetched and the time spent\n"
    "  --step           with --frames: wait for a line on standard input before\n"
    "                   each frame after the first\n"
    "  --quiet          no per-range lines\n"
    "\n"
    "view and light (default: uniform weights, a view-independent choice):\n"
    "  --view X,Y,Z         orthographic, direction from the object to the viewer\n"
    "  --camera EX,EY,EZ,TX,TY,TZ   perspective camera at E looking at T\n"
    "  --up X,Y,Z           camera up (default 0,1,0)\n"
    "  --fov DEG            camera vertical field of view (default 45)\n"
    "  --aspect A           camera width / height (default 1)\n"
    "  --light X,Y,Z        direction from the object to a directional light\n"
    "  --mode M             uniform, view or light; default: light with --light,\n"
    "                       view with a view, else uniform\n"
    "  --lambda L           weight of the screen-space term (default 0.5)\n"
    "  --material IA,ID,IS,KA,KD,KS,M   Blinn-Phong (default 1,1,1,0.2,0.8,1,10)\n"
    "\n"
    "exit status: 0 done, 1 a fetch or decode failed, 2 bad options\n";

static int usage(const char *fmt, const char *arg)
{
    fputs("stream: ", stderr);
    fprintf(stderr, fmt, arg);
    fputs(" (see 'stream --help')\n", stderr);
    return 2;
}

/* n comma-separated finite floats. */
static int floats(const char *s, float *out, int n)
{
    int k = 0;
    while (k < n) {
        char *end;
        float f;
        if (*s == '\0' || *s == ',') return 0;
        f = strtof(s, &end);
        if (end == s || !isfinite(f)) return 0;
        out[k++] = f;
        s = end;
        if (*s == ',') {
            ++s;
            if (k == n) return 0;
        } else if (*s != '\0') {
            return 0;
        }
    }
    return *s == '\0';
}

static int nonzero(const float *v) { return v[0] != 0 || v[1] != 0 || v[2] != 0; }

typedef struct options {
    const char *url, *out;
    const char *budget_s;
    uint64_t budget;
    long level;
    long frames;
    int step, quiet;
    srm_view view;
    float target[3];  /* camera target */
} options;

static int parse(int argc, char **argv, options *o)
{
    const char *view = NULL, *camera = NULL, *up = NULL, *light = NULL, *mode = NULL, *material = NULL;
    const char *fov = "45", *aspect = "1", *lambda = "0.5", *level = NULL, *frames = NULL;
    float f[7];
    int i;
    memset(o, 0, sizeof *o);
    o->level = -1;
    o->frames = 0;
    for (i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char **slot = NULL;
        if (strcmp(a, "--step") == 0) { o->step = 1; continue; }
        if (strcmp(a, "--quiet") == 0) { o->quiet = 1; continue; }
        if (strcmp(a, "-o") == 0) slot = &o->out;
        else if (strcmp(a, "--budget") == 0) slot = &o->budget_s;
        else if (strcmp(a, "--view") == 0) slot = &view;
        else if (strcmp(a, "--camera") == 0) slot = &camera;
        else if (strcmp(a, "--up") == 0) slot = &up;
        else if (strcmp(a, "--fov") == 0) slot = &fov;
        else if (strcmp(a, "--aspect") == 0) slot = &aspect;
        else if (strcmp(a, "--light") == 0) slot = &light;
        else if (strcmp(a, "--mode") == 0) slot = &mode;
        else if (strcmp(a, "--lambda") == 0) slot = &lambda;
        else if (strcmp(a, "--material") == 0) slot = &material;
        else if (strcmp(a, "--level") == 0) slot = &level;
        else if (strcmp(a, "--frames") == 0) slot = &frames;
        else if (a[0] == '-' && a[1] != '\0') return usage("unknown option '%s'", a);
        else if (o->url) return usage("give one URL (got another: '%s')", a);
        else o->url = a;
        if (slot) {
            if (i + 1 >= argc) return usage("%s needs a value", a);
            *slot = argv[++i];
        }
    }
    if (!o->url) return usage("give the container's URL%s", "");
    if (o->budget_s) {
        char *end;
        errno = 0;
        o->budget = strtoull(o->budget_s, &end, 10);
        if (!*o->budget_s || *end || o->budget_s[0] == '-' || errno)
            return usage("--budget takes a byte count (got '%s')", o->budget_s);
    }
    if (level) {
        char *end;
        o->level = strtol(level, &end, 10);
        if (!*level || *end || o->level < 0 || o->level > 8)
            return usage("--level must be an integer in 0..8 (got '%s')", level);
    }
    if (frames) {
        char *end;
        o->frames = strtol(frames, &end, 10);
        if (!*frames || *end || o->frames < 1 || o->frames > 100000)
            return usage("--frames must be an integer in 1..100000 (got '%s')", frames);
        if (!o->budget_s) return usage("--frames needs --budget%s", "");
    }
    if (o->step && !frames) return usage("--step needs --frames%s", "");
    if (view && camera) return usage("give --view or --camera, not both%s", "");
    if (!floats(lambda, f, 1)) return usage("--lambda takes a finite number (got '%s')", lambda);
    o->view.lambda = f[0];
    if (view) {
        if (!floats(view, o->view.view, 3)) return usage("--view takes 3 comma-separated numbers (got '%s')", view);
        if (!nonzero(o->view.view)) return usage("--view must not be the zero vector%s", "");
    }
    if (camera) {
        if (!floats(camera, f, 6)) return usage("--camera takes 6 comma-separated numbers (got '%s')", camera);
        o->view.perspective = 1;
        for (i = 0; i < 3; ++i) {
            o->view.eye[i] = f[i];
            o->target[i] = f[3 + i];
            o->view.forward[i] = f[3 + i] - f[i];
        }
        if (!nonzero(o->view.forward)) return usage("--camera: the eye and the target coincide%s", "");
        o->view.up[0] = 0, o->view.up[1] = 1, o->view.up[2] = 0;
        if (up && !floats(up, o->view.up, 3)) return usage("--up takes 3 comma-separated numbers (got '%s')", up);
        if (!floats(fov, f, 1)) return usage("--fov takes a finite number (got '%s')", fov);
        o->view.fov_y = f[0] * 3.14159265f / 180.0f;
        if (!floats(aspect, f, 1)) return usage("--aspect takes a finite number (got '%s')", aspect);
        o->view.aspect = f[0];
    }
    if (light) {
        if (!floats(light, o->view.light, 3))
            return usage("--light takes 3 comma-separated numbers (got '%s')", light);
        if (!nonzero(o->view.light)) return usage("--light must not be the zero vector%s", "");
    }
    if (material) {
        if (!floats(material, f, 7))
            return usage("--material takes 7 comma-separated numbers (got '%s')", material);
        o->view.material.ia = f[0], o->view.material.id = f[1], o->view.material.is = f[2];
        o->view.material.ka = f[3], o->view.material.kd = f[4], o->view.material.ks = f[5];
        o->view.material.m = f[6];
    }
    if (!mode) o->view.mode = !(view || camera) ? SRM_MODE_UNIFORM : light ? SRM_MODE_VIEW_LIGHT : SRM_MODE_VIEW;
    else if (strcmp(mode, "uniform") == 0) o->view.mode = SRM_MODE_UNIFORM;
    else if (strcmp(mode, "view") == 0) o->view.mode = SRM_MODE_VIEW;
    else if (strcmp(mode, "light") == 0) o->view.mode = SRM_MODE_VIEW_LIGHT;
    else return usage("--mode takes uniform, view or light (got '%s')", mode);
    if (o->view.mode != SRM_MODE_UNIFORM && !(view || camera)) return usage("--mode %s needs --view or --camera", mode);
    if (o->view.mode == SRM_MODE_VIEW_LIGHT && !light) return usage("--mode light needs --light%s", "");
    if (!o->budget_s && o->view.mode != SRM_MODE_UNIFORM)
        return usage("a view needs --budget (everything would be fetched)%s", "");
    return 0;
}

/* v rotated by `angle` about the unit axis a (Rodrigues). */
static void rotate(float *v, const float *a, double angle)
{
    const double c = cos(angle), s = sin(angle);
    const double d = (double)a[0] * v[0] + (double)a[1] * v[1] + (double)a[2] * v[2];
    const double x = v[0], y = v[1], z = v[2];
    v[0] = (float)(x * c + (a[1] * z - a[2] * y) * s + a[0] * d * (1 - c));
    v[1] = (float)(y * c + (a[2] * x - a[0] * z) * s + a[1] * d * (1 - c));
    v[2] = (float)(z * c + (a[0] * y - a[1] * x) * s + a[2] * d * (1 - c));
}

/* The view of frame k of n: the first view turned k/n of a full turn about
 * the up axis (a camera's eye about its target); the light stays. */
static srm_view frame_view(const options *o, long k, long n)
{
    srm_view v = o->view;
    float axis[3] = {0, 1, 0};
    const double angle = 6.283185307179586 * (double)k / (double)n;
    int i;
    if (k == 0) return v;
    if (v.perspective) {
        const double len = sqrt((double)v.up[0] * v.up[0] + (double)v.up[1] * v.up[1] + (double)v.up[2] * v.up[2]);
        for (i = 0; i < 3; ++i) axis[i] = len > 0 ? (float)(v.up[i] / len) : axis[i];
        for (i = 0; i < 3; ++i) v.eye[i] = o->view.eye[i] - o->target[i];
        rotate(v.eye, axis, angle);
        for (i = 0; i < 3; ++i) {
            v.eye[i] += o->target[i];
            v.forward[i] = o->target[i] - v.eye[i];
        }
    } else {
        rotate(v.view, axis, angle);
    }
    return v;
}

/* ---- the client ------------------------------------------------------------ */

typedef struct client {
    http h;
    srm_info info;
    srm_decoder *dec;
    void *plan_ws;
    size_t plan_ws_size;
    uint32_t *target;
    float *weights;
    srm_range *ranges;
    uint32_t max_ranges;
    uint32_t *range_chunks;   /* per range: chunks, first and last layer, */
    uint32_t *range_layers;   /* and the model distortion they take off */
    double *range_gain;
    int quiet;
    /* per refinement */
    uint64_t parts_bytes, chunk_bytes;
    unsigned parts, chunk_ranges;
    double ms_select, ms_feed, ms_fetch;
} client;

static const char *describe(srm_error e) { return srm_error_string(e); }

/* Where each chosen chunk lies among the ranges, and what it is worth. */
static void account(client *c, const srm_tables *t, uint32_t n)
{
    uint32_t s, j, r;
    for (r = 0; r < n; ++r) {
        c->range_chunks[r] = 0;
        c->range_layers[2 * r] = 0xFFFFFFFFu;
        c->range_layers[2 * r + 1] = 0;
        c->range_gain[r] = 0;
    }
    for (s = 0; s < t->num_segments; ++s) {
        const uint32_t held = t->seg_held ? t->seg_held[s] : 0;
        double g = held ? t->chunk_g[t->seg_first[s] + held - 1] : t->seg_g0[s];
        for (j = held; j < c->target[s]; ++j) {
            const uint32_t k = t->seg_first[s] + j;
            const uint64_t off = t->chunk_offset[k];
            uint32_t lo = 0, hi = n;
            const double gj = t->chunk_g[k];
            if (!t->chunk_size[k]) {
                g = gj;
                continue;
            }
            while (hi - lo > 1) { /* ranges come in file order */
                const uint32_t mid = lo + (hi - lo) / 2;
                if (c->ranges[mid].offset <= off) lo = mid;
                else hi = mid;
            }
            if (lo < n && off >= c->ranges[lo].offset && off < c->ranges[lo].offset + c->ranges[lo].size) {
                ++c->range_chunks[lo];
                if (j < c->range_layers[2 * lo]) c->range_layers[2 * lo] = j;
                if (j > c->range_layers[2 * lo + 1]) c->range_layers[2 * lo + 1] = j;
                c->range_gain[lo] += (double)c->weights[s] * (g - gj);
            }
            g = gj;
        }
    }
}

/* Spends up to `budget` more bytes under `view`, as srmesh decode does. */
static int refine(client *c, uint64_t budget, const srm_view *view)
{
    srm_error e;
    srm_tables t;
    uint32_t n = 0, r;
    size_t room;
    unsigned char *buf;
    double t0;
    c->parts_bytes = c->chunk_bytes = 0;
    c->parts = c->chunk_ranges = 0;
    c->ms_select = c->ms_feed = 0;
    c->ms_fetch = c->h.ms;
    for (;;) {
        srm_plan p;
        t0 = now_ms();
        e = srm_decoder_plan(c->dec, view, budget, c->plan_ws, c->plan_ws_size, c->target, &p);
        c->ms_select += now_ms() - t0;
        if (e != SRM_OK) {
            fail("planning the next fetch: %s", describe(e));
            return 1;
        }
        if (!p.part_size) break;
        {
            srm_status st;
            srm_decoder_status(c->dec, &st);
            buf = scratch(&room);
            if (p.part_size > room) {
                fail("index part %u is %llu bytes, more than the %lu bytes left in the arena", st.parts_held,
                     (unsigned long long)p.part_size, (unsigned long)room);
                return 1;
            }
            if (http_get(&c->h, p.part_offset, p.part_size, buf, 0, "an index part") < 0) return 1;
            t0 = now_ms();
            e = srm_decoder_feed(c->dec, p.part_offset, buf, (size_t)p.part_size);
            c->ms_feed += now_ms() - t0;
            if (e != SRM_OK) {
                fail("index part %u (bytes %llu..%llu) does not decode: %s%s", st.parts_held,
                     (unsigned long long)p.part_offset, (unsigned long long)(p.part_offset + p.part_size),
                     describe(e), e == SRM_E_CRC ? " (its check byte does not match)" : "");
                return 1;
            }
            if (!c->quiet)
                printf("  range %llu-%llu (%llu bytes): index part %u\n", (unsigned long long)p.part_offset,
                       (unsigned long long)(p.part_offset + p.part_size - 1), (unsigned long long)p.part_size,
                       st.parts_held);
            budget -= p.part_size;
            c->parts_bytes += p.part_size;
            ++c->parts;
        }
    }
    t0 = now_ms();
    e = srm_decoder_tables(c->dec, &t);
    if (e == SRM_OK) e = srm_select_ranges(&t, NULL, c->target, c->ranges, c->max_ranges, &n);
    if (e == SRM_OK && !c->quiet) e = srm_weights(&t, view, c->weights);
    c->ms_select += now_ms() - t0;
    if (e != SRM_OK) {
        fail("choosing the chunks: %s", describe(e));
        return 1;
    }
    if (!c->quiet) account(c, &t, n);
    for (r = 0; r < n; ++r) {
        const srm_range *g = &c->ranges[r];
        buf = scratch(&room);
        if (g->size > room) {
            fail("a range of %llu bytes is more than the %lu bytes left in the arena", (unsigned long long)g->size,
                 (unsigned long)room);
            return 1;
        }
        if (http_get(&c->h, g->offset, g->size, buf, 0, "chunks") < 0) return 1;
        t0 = now_ms();
        e = srm_decoder_feed(c->dec, g->offset, buf, (size_t)g->size);
        c->ms_feed += now_ms() - t0;
        if (e != SRM_OK) {
            fail("the chunks at bytes %llu..%llu do not decode: %s", (unsigned long long)g->offset,
                 (unsigned long long)(g->offset + g->size), describe(e));
            return 1;
        }
        if (!c->quiet) {
            printf("  range %llu-%llu (%llu bytes): %u chunk%s", (unsigned long long)g->offset,
                   (unsigned long long)(g->offset + g->size - 1), (unsigned long long)g->size, c->range_chunks[r],
                   c->range_chunks[r] == 1 ? "" : "s");
            if (c->range_chunks[r]) {
                if (c->range_layers[2 * r] == c->range_layers[2 * r + 1])
                    printf(" of layer %u", c->range_layers[2 * r]);
                else
                    printf(" of layers %u..%u", c->range_layers[2 * r], c->range_layers[2 * r + 1]);
            }
            printf(", model distortion -%.4g\n", c->range_gain[r]);
        }
        c->chunk_bytes += g->size;
        ++c->chunk_ranges;
    }
    c->ms_fetch = c->h.ms - c->ms_fetch;
    return 0;
}

/* The rest of the file after the head, front to back (no --budget). */
static int fetch_rest(client *c)
{
    const uint64_t at = c->info.head_size, size = c->info.file_size - c->info.head_size;
    size_t room;
    unsigned char *buf = scratch(&room);
    uint64_t taken = 0;
    srm_error e;
    if (!size) return 0;
    if (size > room) {
        fail("the rest of the file (%llu bytes) is more than the %lu bytes left in the arena; give --budget",
             (unsigned long long)size, (unsigned long)room);
        return 1;
    }
    if (http_get(&c->h, at, size, buf, 0, "the rest of the file") < 0) return 1;
    e = srm_decoder_feed_stream(c->dec, at, buf, (size_t)size, &taken);
    if (e != SRM_OK) {
        fail("the file after the head does not decode: %s", describe(e));
        return 1;
    }
    if (!c->quiet)
        printf("  range %llu-%llu (%llu bytes): the rest of the file\n", (unsigned long long)at,
               (unsigned long long)(c->info.file_size - 1), (unsigned long long)size);
    return 0;
}

static int write_obj(const char *path, const srm_mesh *m)
{
    FILE *f = fopen(path, "w");
    uint32_t i;
    if (!f) {
        fail("cannot open '%s' for writing: %s", path, strerror(errno));
        return 1;
    }
    for (i = 0; i < m->num_vertices; ++i)
        fprintf(f, "v %.9g %.9g %.9g\n", m->positions[3 * i], m->positions[3 * i + 1], m->positions[3 * i + 2]);
    for (i = 0; i < m->num_faces; ++i)
        fprintf(f, "f %u %u %u\n", m->indices[3 * i] + 1, m->indices[3 * i + 1] + 1, m->indices[3 * i + 2] + 1);
    if (fclose(f) != 0) {
        fail("error while writing '%s'", path);
        return 1;
    }
    return 0;
}

static int run(const options *o, client *c)
{
    static unsigned char first[SRM_HEADER_MAX];
    long long got;
    srm_error e;
    uint32_t level;
    size_t wsize, room;
    void *ws;
    unsigned char *head;
    srm_mesh mesh;
    long frames = o->frames ? o->frames : 1, k;
    double t0, ms_rebuild = 0;

    /* 1. The header. */
    got = http_get(&c->h, 0, SRM_HEADER_MAX, first, 1, "the header");
    if (got < 0) return 1;
    e = srm_read_header(first, (size_t)got, &c->info);
    if (e == SRM_E_MAGIC || (e == SRM_E_TRUNCATED && got < SRM_HEADER_MAX)) {
        fail("%s is not an srmesh container (%s)", o->url,
             e == SRM_E_MAGIC ? "it does not start with the container's magic" : "it is too short for a header");
        return 1;
    }
    if (e != SRM_OK) {
        fail("%s: the container's header does not read: %s", o->url, describe(e));
        return 1;
    }
    if (c->h.total && c->h.total != c->info.file_size) {
        fail("%s is %llu bytes on the server; its header says %llu (truncated, or not the whole container)",
             o->url, (unsigned long long)c->h.total, (unsigned long long)c->info.file_size);
        return 1;
    }
    if (o->budget_s && o->budget < c->info.head_size) {
        fail("the budget is below the head (header, base mesh, index part 0): %llu bytes",
             (unsigned long long)c->info.head_size);
        return 1;
    }

    /* 2. The workspaces, from the header alone. */
    level = o->level < 0 ? c->info.levels : (uint32_t)o->level;
    if (level > c->info.levels) {
        fail("the container has %u levels; --level %u is beyond them", c->info.levels, level);
        return 1;
    }
    wsize = srm_decoder_workspace_size(&c->info, level);
    c->plan_ws_size = srm_plan_workspace_size(&c->info);
    c->max_ranges = c->info.num_segments * c->info.layers + 1;
    if (!wsize || !c->plan_ws_size) {
        fail("the mesh at level %u is too large for this machine", level);
        return 1;
    }
    ws = carve(wsize);
    c->plan_ws = ws ? carve(c->plan_ws_size) : NULL;
    c->target = c->plan_ws ? (uint32_t *)carve(c->info.num_segments * sizeof(uint32_t)) : NULL;
    c->weights = c->target ? (float *)carve(c->info.num_segments * sizeof(float)) : NULL;
    c->ranges = c->weights ? (srm_range *)carve(c->max_ranges * sizeof(srm_range)) : NULL;
    c->range_chunks = c->ranges ? (uint32_t *)carve(c->max_ranges * sizeof(uint32_t)) : NULL;
    c->range_layers = c->range_chunks ? (uint32_t *)carve(2 * c->max_ranges * sizeof(uint32_t)) : NULL;
    c->range_gain = c->range_layers ? (double *)carve(c->max_ranges * sizeof(double)) : NULL;
    head = c->range_gain ? scratch(&room) : NULL;
    if (!head || room < c->info.head_size) {
        fail("the decoder at level %u needs %lu bytes of workspace, the plan %lu, the head %llu: more than "
             "this build's arena of %lu bytes (build with -DSTREAM_ARENA_BYTES=N, or ask for a coarser --level)",
             level, (unsigned long)wsize, (unsigned long)c->plan_ws_size, (unsigned long long)c->info.head_size,
             (unsigned long)sizeof arena);
        return 1;
    }

    /* 3. The head: the header's bytes, then the rest. */
    memcpy(head, first, (size_t)got);
    if ((uint64_t)got < c->info.head_size &&
        http_get(&c->h, (uint64_t)got, c->info.head_size - (uint64_t)got, head + got, 0, "the head") < 0)
        return 1;
    e = srm_decoder_init(&c->dec, ws, wsize, head, (size_t)c->info.head_size, level);
    if (e != SRM_OK) {
        fail("%s: the head (header, base mesh, index part 0) does not decode: %s%s", o->url, describe(e),
             e == SRM_E_CRC ? " (a CRC of the head does not match)" : "");
        return 1;
    }
    c->info = *srm_decoder_info(c->dec);
    printf("container  %llu bytes, %u levels, %u layers, %u segments; head %llu bytes (range 0-%llu)\n",
           (unsigned long long)c->info.file_size, c->info.levels, c->info.layers, c->info.num_segments,
           (unsigned long long)c->info.head_size, (unsigned long long)(c->info.head_size - 1));
    printf("arena      %lu of %lu bytes: decoder workspace %lu (level %u), plan %lu\n", (unsigned long)arena_used,
           (unsigned long)sizeof arena, (unsigned long)wsize, level, (unsigned long)c->plan_ws_size);

    /* 4. Index parts and chunks, frame by frame. */
    if (!o->budget_s) {
        if (fetch_rest(c)) return 1;
        frames = 0;
    }
    if (o->frames)
        printf("%5s %10s %10s %7s %7s %9s %9s %9s %10s  %s\n", "frame", "fetched", "total", "parts", "ranges",
               "select ms", "fetch ms", "feed ms", "rebuild ms", "view (camera: eye)");
    for (k = 0; k < frames; ++k) {
        const srm_view v = frame_view(o, k, frames);
        const uint64_t allowance = c->info.head_size + (o->budget - c->info.head_size) * (uint64_t)(k + 1) /
                                                           (uint64_t)frames;
        const uint64_t before = c->h.fetched;
        if (o->step && k > 0) {
            char line[64];
            printf("frame %ld done; press Enter for the next\n", k);
            fflush(stdout);
            if (!fgets(line, sizeof line, stdin)) return 0;
        }
        if (refine(c, allowance > c->h.fetched ? allowance - c->h.fetched : 0, &v)) return 1;
        if (o->frames) {
            t0 = now_ms();
            e = srm_decoder_reconstruct(c->dec, &mesh);
            ms_rebuild = now_ms() - t0;
            if (e != SRM_OK) {
                fail("rebuilding the mesh: %s", describe(e));
                return 1;
            }
            {
                const float *d = v.perspective ? v.eye : v.view;
                printf("%5ld %10llu %10llu %7u %7u %9.3f %9.3f %9.3f %10.3f  %.9g,%.9g,%.9g\n", k + 1,
                       (unsigned long long)(c->h.fetched - before), (unsigned long long)c->h.fetched, c->parts,
                       c->chunk_ranges, c->ms_select, c->ms_fetch, c->ms_feed, ms_rebuild, d[0], d[1], d[2]);
            }
            fflush(stdout);
        }
    }

    /* 5. The mesh. */
    t0 = now_ms();
    e = srm_decoder_reconstruct(c->dec, &mesh);
    ms_rebuild = now_ms() - t0;
    if (e != SRM_OK) {
        fail("rebuilding the mesh: %s", describe(e));
        return 1;
    }
    {
        srm_status st;
        srm_decoder_status(c->dec, &st);
        if (o->budget_s && c->h.fetched > o->budget) {
            fail("fetched %llu bytes, more than the budget of %llu", (unsigned long long)c->h.fetched,
                 (unsigned long long)o->budget);
            return 1;
        }
        printf("fetched    %llu bytes in %u requests (%.1f%% of the file%s%s): head %llu, index parts %u of %u, "
               "%u chunks\n",
               (unsigned long long)c->h.fetched, c->h.requests,
               100.0 * (double)c->h.fetched / (double)c->info.file_size, o->budget_s ? ", budget " : "",
               o->budget_s ? o->budget_s : "", (unsigned long long)c->info.head_size, st.parts_held,
               c->info.layers, st.chunks_held);
        printf("decoded    level %u: %u vertices, %u faces (rebuilt in %.3f ms)\n", mesh.level, mesh.num_vertices,
               mesh.num_faces, ms_rebuild);
    }
    if (o->out) {
        if (write_obj(o->out, &mesh)) return 1;
        printf("written    %s\n", o->out);
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    static client c;
    int rc, i;
    for (i = 1; i < argc; ++i)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(help, stdout);
            return 0;
        }
    if ((rc = parse(argc, argv, &o)) != 0) return rc;
    c.quiet = o.quiet;
    if (curl_global_init(CURL_GLOBAL_DEFAULT) != CURLE_OK || !(c.h.curl = curl_easy_init())) {
        fail("cannot start libcurl");
        return 1;
    }
    c.h.url = o.url;
    curl_easy_setopt(c.h.curl, CURLOPT_URL, o.url);
    curl_easy_setopt(c.h.curl, CURLOPT_ERRORBUFFER, c.h.curl_error);
    curl_easy_setopt(c.h.curl, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(c.h.curl, CURLOPT_WRITEFUNCTION, on_body);
    curl_easy_setopt(c.h.curl, CURLOPT_FOLLOWLOCATION, 1L);
    curl_easy_setopt(c.h.curl, CURLOPT_CONNECTTIMEOUT, 10L);
    curl_easy_setopt(c.h.curl, CURLOPT_USERAGENT, "srmesh-stream/0.1");
    rc = run(&o, &c);
    curl_easy_cleanup(c.h.curl);
    curl_global_cleanup();
    return rc;
}
