/*
 * srmesh_wasm.c - the decoder's entry points for JavaScript (srmesh.js),
 * built with the decoder into one WebAssembly module by `make wasm`.
 *
 * One module instance holds one decoder. Memory is the module's linear
 * memory: a bump allocator above the static data hands out the decoder's
 * workspace (sized by srm_decoder_workspace_size), the plan's workspace
 * (srm_plan_workspace_size), the per-segment arrays and a transfer buffer
 * that JavaScript fills with each response before it is fed. Nothing is
 * freed but all at once (srmw_reset). 64-bit offsets and sizes cross the
 * boundary as doubles (exact up to 2^53).
 *
 * The module links no C library. Its only imports are env.tan and env.pow
 * (srmesh.js gives Math.tan and Math.pow), which the weights call for a
 * perspective camera and for a Blinn-Phong exponent that is not a small
 * whole number; a C library's would be most of the module.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "srmesh.h"

#define EXPORT(name) __attribute__((export_name(#name)))

extern unsigned char __heap_base;

static uintptr_t heap_top;
static unsigned char *buffer;
static size_t buffer_size;
static srm_info info;
static srm_decoder *dec;
static void *plan_ws;
static size_t plan_ws_size;
static uint32_t *target;
static srm_range *ranges;
static uint32_t max_ranges, num_ranges;
static srm_plan plan;
static srm_mesh mesh;
static size_t workspace_size;
static float view_args[32];

/* The module links no C library: memcpy and memset are the bulk-memory
 * instructions, and this is the one other function the decoder calls. */
int memcmp(const void *a, const void *b, size_t n)
{
    const unsigned char *p = (const unsigned char *)a, *q = (const unsigned char *)b;
    for (; n; --n, ++p, ++q)
        if (*p != *q) return *p < *q ? -1 : 1;
    return 0;
}

/* size bytes, 16-aligned, growing the memory as needed; NULL if it cannot. */
static void *grab(size_t size)
{
    uintptr_t at, end;
    size_t have;
    if (!heap_top) heap_top = (uintptr_t)&__heap_base;
    at = (heap_top + 15u) & ~(uintptr_t)15u;
    if (size > SIZE_MAX - at) return NULL;
    end = at + size;
    have = __builtin_wasm_memory_size(0) * 65536u;
    if (end > have && __builtin_wasm_memory_grow(0, (end - have + 65535u) / 65536u) == (size_t)-1) return NULL;
    heap_top = end;
    return (void *)at;
}

/* Forgets the decoder and everything allocated. */
EXPORT(srmw_reset) void srmw_reset(void)
{
    heap_top = 0;
    buffer = NULL;
    buffer_size = 0;
    dec = NULL;
    memset(&info, 0, sizeof info);
    memset(&mesh, 0, sizeof mesh);
}

/* A buffer of at least size bytes for the next response (its address may
 * change between calls). */
EXPORT(srmw_buffer) unsigned char *srmw_buffer(uint32_t size)
{
    if (size > buffer_size || !buffer) {
        unsigned char *b = (unsigned char *)grab(size ? size : 1);
        if (!b) return NULL;
        buffer = b;
        buffer_size = size;
    }
    return buffer;
}

/* The header from the first size bytes of the buffer. */
EXPORT(srmw_read_header) int srmw_read_header(uint32_t size)
{
    if (!buffer) return SRM_E_INVALID_ARGUMENT;
    return (int)srm_read_header(buffer, size, &info);
}

/* Fields of the header: 0 head_size, 1 file_size, 2 levels, 3 layers,
 * 4 num_segments, 5 header_size, 6 version, 7 num_base_vertices,
 * 8 num_base_faces, 9 flags. */
EXPORT(srmw_info) double srmw_info(int field)
{
    switch (field) {
    case 0: return (double)info.head_size;
    case 1: return (double)info.file_size;
    case 2: return info.levels;
    case 3: return info.layers;
    case 4: return info.num_segments;
    case 5: return info.header_size;
    case 6: return info.version;
    case 7: return info.num_base_vertices;
    case 8: return info.num_base_faces;
    case 9: return info.flags;
    default: return -1;
    }
}

/* A decoder at `level` (negative: the finest) from the head in the buffer:
 * the workspaces are sized by the library's queries and taken from the
 * module's memory. */
EXPORT(srmw_init) int srmw_init(int level)
{
    const uint32_t l = level < 0 ? info.levels : (uint32_t)level;
    void *ws;
    srm_error e;
    if (!buffer || buffer_size < info.head_size) return SRM_E_TRUNCATED;
    if (l > info.levels) return SRM_E_INVALID_ARGUMENT;
    workspace_size = srm_decoder_workspace_size(&info, l);
    plan_ws_size = srm_plan_workspace_size(&info);
    max_ranges = info.num_segments * info.layers + 1;
    if (!workspace_size || !plan_ws_size) return SRM_E_LIMIT;
    ws = grab(workspace_size);
    plan_ws = ws ? grab(plan_ws_size) : NULL;
    target = plan_ws ? (uint32_t *)grab(info.num_segments * sizeof(uint32_t)) : NULL;
    ranges = target ? (srm_range *)grab(max_ranges * sizeof(srm_range)) : NULL;
    if (!ranges) return SRM_E_LIMIT;
    e = srm_decoder_init(&dec, ws, workspace_size, buffer, (size_t)info.head_size, l);
    if (e != SRM_OK) {
        dec = NULL;
        return (int)e;
    }
    info = *srm_decoder_info(dec);
    /* The head's buffer lies below the workspace: take a new one. */
    buffer = NULL;
    buffer_size = 0;
    return SRM_OK;
}

EXPORT(srmw_workspace_size) double srmw_workspace_size(void) { return (double)workspace_size; }

EXPORT(srmw_memory_used) double srmw_memory_used(void) { return (double)heap_top; }

/* Where the view's numbers go before srmw_plan: mode, perspective, view[3],
 * eye[3], target[3] (a camera looks from eye to target), up[3], fov
 * (degrees), aspect, light[3], lambda, material[7] (all zero: the
 * paper's). The field of view and the camera's direction are computed here
 * in single precision, as the command line computes them. */
EXPORT(srmw_view_args) float *srmw_view_args(void) { return view_args; }

static void make_view(srm_view *v)
{
    const float *a = view_args;
    int i;
    memset(v, 0, sizeof *v);
    v->mode = (srm_mode)(int)a[0];
    v->perspective = (int)a[1];
    for (i = 0; i < 3; ++i) {
        v->view[i] = a[2 + i];
        v->eye[i] = a[5 + i];
        v->forward[i] = a[8 + i] - a[5 + i];
        v->up[i] = a[11 + i];
        v->light[i] = a[16 + i];
    }
    v->fov_y = a[14] * 3.14159265f / 180.0f; /* as the command line converts it */
    v->aspect = a[15];
    v->lambda = a[19];
    v->material.ia = a[20], v->material.id = a[21], v->material.is = a[22];
    v->material.ka = a[23], v->material.kd = a[24], v->material.ks = a[25];
    v->material.m = a[26];
}

/* The next step for `budget` more bytes under the view: an index part
 * (srmw_plan_part) or chunks, whose ranges srmw_range gives. */
EXPORT(srmw_plan) int srmw_plan(double budget)
{
    srm_view v;
    srm_error e;
    srm_tables t;
    if (!dec) return SRM_E_INVALID_ARGUMENT;
    make_view(&v);
    num_ranges = 0;
    e = srm_decoder_plan(dec, &v, budget > 0 ? (uint64_t)budget : 0, plan_ws, plan_ws_size, target, &plan);
    if (e != SRM_OK || plan.part_size) return (int)e;
    if ((e = srm_decoder_tables(dec, &t)) != SRM_OK) return (int)e;
    return (int)srm_select_ranges(&t, NULL, target, ranges, max_ranges, &num_ranges);
}

/* 0: the part's offset, 1: its size (0: no part, chunks instead), 2: chunk
 * bytes chosen, 3: the number of ranges. */
EXPORT(srmw_plan_result) double srmw_plan_result(int field)
{
    switch (field) {
    case 0: return (double)plan.part_offset;
    case 1: return (double)plan.part_size;
    case 2: return (double)plan.bytes;
    case 3: return num_ranges;
    default: return -1;
    }
}

EXPORT(srmw_range_offset) double srmw_range_offset(uint32_t i) { return i < num_ranges ? (double)ranges[i].offset : -1; }
EXPORT(srmw_range_size) double srmw_range_size(uint32_t i) { return i < num_ranges ? (double)ranges[i].size : -1; }

/* Feeds the first size bytes of the buffer as file bytes from offset. */
EXPORT(srmw_feed) int srmw_feed(double offset, uint32_t size)
{
    if (!dec || !buffer || size > buffer_size) return SRM_E_INVALID_ARGUMENT;
    return (int)srm_decoder_feed(dec, (uint64_t)offset, buffer, size);
}

/* 0 parts held, 1 bytes held, 2 chunks held, 3 next part's offset, 4 its size. */
EXPORT(srmw_status) double srmw_status(int field)
{
    srm_status st;
    if (!dec || srm_decoder_status(dec, &st) != SRM_OK) return -1;
    switch (field) {
    case 0: return st.parts_held;
    case 1: return (double)st.bytes_held;
    case 2: return st.chunks_held;
    case 3: return (double)st.next_part_offset;
    case 4: return (double)st.next_part_size;
    default: return -1;
    }
}

EXPORT(srmw_reconstruct) int srmw_reconstruct(void)
{
    if (!dec) return SRM_E_INVALID_ARGUMENT;
    return (int)srm_decoder_reconstruct(dec, &mesh);
}

EXPORT(srmw_mesh_level) uint32_t srmw_mesh_level(void) { return mesh.level; }
EXPORT(srmw_mesh_vertices) uint32_t srmw_mesh_vertices(void) { return mesh.num_vertices; }
EXPORT(srmw_mesh_faces) uint32_t srmw_mesh_faces(void) { return mesh.num_faces; }
EXPORT(srmw_mesh_positions) const float *srmw_mesh_positions(void) { return mesh.positions; }
EXPORT(srmw_mesh_grid_positions) const int32_t *srmw_mesh_grid_positions(void) { return mesh.grid_positions; }
EXPORT(srmw_mesh_indices) const uint32_t *srmw_mesh_indices(void) { return mesh.indices; }
