/*
 * test_draco.c - the Draco base-mesh decoder against the frozen vectors in
 * spec/vectors/draco, and against every prefix, bit flip and byte change of
 * them. Each input is copied into an allocation of exactly its size, so an
 * AddressSanitizer build reports any read past the end.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "srmesh.h"
#include "vectors_common.h"

#define VECTOR_DIR "spec/vectors/draco/"
#define MAX_VECTORS 64

typedef struct vector {
    char file[64];
    int error;
    unsigned faces, points, bits;
    char index_coding[16], position_coding[16];
    int prediction;
    unsigned crc_indices, crc_grid, crc_floats;
    uint8_t *data;
    size_t size;
} vector;

static vector g_vectors[MAX_VECTORS];
static int g_count;

static int load_vectors(void **state)
{
    FILE *f = fopen(VECTOR_DIR "VECTORS", "r");
    char line[512];
    (void)state;
    if (!f) {
        fprintf(stderr, "cannot open " VECTOR_DIR "VECTORS (run the tests from the project root)\n");
        return -1;
    }
    while (fgets(line, sizeof line, f) && g_count < MAX_VECTORS) {
        vector *v = &g_vectors[g_count];
        char path[128];
        if (line[0] == '#' || line[0] == '\n') continue;
        memset(v, 0, sizeof *v);
        if (sscanf(line, "%63s %d", v->file, &v->error) != 2) continue;
        if (v->error == 0 &&
            sscanf(line, "%*s %*d %u %u %u %15s %15s %d %x %x %x", &v->faces, &v->points, &v->bits,
                   v->index_coding, v->position_coding, &v->prediction, &v->crc_indices, &v->crc_grid,
                   &v->crc_floats) != 9) {
            fprintf(stderr, "malformed line in VECTORS: %s", line);
            fclose(f);
            return -1;
        }
        snprintf(path, sizeof path, VECTOR_DIR "%s", v->file);
        v->data = read_all(path, &v->size);
        if (!v->data) {
            fprintf(stderr, "cannot read %s\n", path);
            fclose(f);
            return -1;
        }
        ++g_count;
    }
    fclose(f);
    return g_count > 0 ? 0 : -1;
}

static int free_vectors(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < g_count; ++i) free(g_vectors[i].data);
    return 0;
}

/* Probe, size, decode; the input lives in its own exact-size allocation. */
static srm_error decode_copy(const uint8_t *src, size_t size, srm_draco_mesh *m, void **ws_out)
{
    uint8_t *copy = (uint8_t *)malloc(size ? size : 1);
    srm_draco_info info;
    srm_error e;
    void *ws = NULL;
    memcpy(copy, src, size);
    memset(m, 0xA5, sizeof *m);
    e = srm_draco_probe(copy, size, &info);
    if (e != SRM_OK) {
        /* decode must fail the same way, and zero its output. */
        uint8_t small[16];
        assert_int_equal(srm_draco_decode(copy, size, small, sizeof small, m), e);
        assert_null(m->indices);
    } else {
        size_t n = srm_draco_workspace_size(&info);
        assert_true(n > 0);
        /* Generous caps keep corrupted counts from asking for gigabytes. */
        if (n > ((size_t)256 << 20)) {
            free(copy);
            return SRM_E_LIMIT;
        }
        ws = malloc(n);
        assert_non_null(ws);
        e = srm_draco_decode(copy, size, ws, n, m);
    }
    free(copy);
    if (ws_out) *ws_out = ws;
    else free(ws);
    return e;
}

static const char *coding_word(int c)
{
    switch (c) {
    case SRM_DRACO_CODING_TAGGED: return "tagged";
    case SRM_DRACO_CODING_RAW: return "raw";
    case SRM_DRACO_CODING_PLAIN: return "plain";
    default: return "none";
    }
}

/* What the decoder promises for any stream it accepts. */
static void check_invariants(const srm_draco_mesh *m)
{
    size_t i;
    for (i = 0; i < 3 * (size_t)m->info.num_faces; ++i) assert_true(m->indices[i] < m->info.num_points);
    for (i = 0; i < 3 * (size_t)m->info.num_points; ++i) {
        assert_true(m->positions[i] >= 0);
        assert_true((uint32_t)m->positions[i] < (1u << m->grid.bits));
    }
    assert_true(m->grid.bits >= 8 && m->grid.bits <= 20);
}

static void test_vectors_decode_to_their_hashes(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < g_count; ++i) {
        const vector *v = &g_vectors[i];
        srm_draco_mesh m;
        void *ws = NULL;
        srm_error e = decode_copy(v->data, v->size, &m, &ws);
        if (e != (srm_error)v->error)
            fail_msg("%s: got error %d (%s), VECTORS says %d", v->file, e, srm_error_string(e), v->error);
        if (e == SRM_OK) {
            float *f = (float *)malloc(12 * (size_t)m.info.num_points + 1);
            assert_int_equal(m.info.num_faces, v->faces);
            assert_int_equal(m.info.num_points, v->points);
            assert_int_equal(m.grid.bits, v->bits);
            assert_string_equal(coding_word(m.info.index_coding), v->index_coding);
            assert_string_equal(coding_word(m.info.position_coding), v->position_coding);
            assert_int_equal(m.info.prediction, v->prediction);
            assert_int_equal(crc32_words(m.indices, 3 * (size_t)m.info.num_faces), v->crc_indices);
            assert_int_equal(crc32_words(m.positions, 3 * (size_t)m.info.num_points), v->crc_grid);
            srm_grid_to_float(&m.grid, m.positions, m.info.num_points, f);
            assert_int_equal(crc32_words(f, 3 * (size_t)m.info.num_points), v->crc_floats);
            check_invariants(&m);
            free(f);
        } else {
            assert_null(m.indices); /* *out is zeroed on error */
        }
        free(ws);
    }
}

/* Every proper prefix of a valid stream is an error, not a crash. */
static void test_every_prefix_is_an_error(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < g_count; ++i) {
        size_t n;
        if (g_vectors[i].error != 0) continue;
        for (n = 0; n < g_vectors[i].size; ++n) {
            srm_draco_mesh m;
            srm_error e = decode_copy(g_vectors[i].data, n, &m, NULL);
            if (e == SRM_OK) fail_msg("%s: prefix of %zu bytes decoded", g_vectors[i].file, n);
        }
    }
}

/* Flipping any single bit may give an error or another valid mesh, but
 * never a crash, and an accepted result keeps the decoder's promises. */
static void test_bit_flips_never_crash(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < g_count; ++i) {
        const vector *v = &g_vectors[i];
        uint8_t *mut;
        size_t bit, accepted = 0;
        if (v->error != 0) continue;
        mut = (uint8_t *)malloc(v->size);
        for (bit = 0; bit < 8 * v->size; ++bit) {
            srm_draco_mesh m;
            void *ws = NULL;
            srm_error e;
            memcpy(mut, v->data, v->size);
            mut[bit / 8] ^= (uint8_t)(1u << (bit % 8));
            e = decode_copy(mut, v->size, &m, &ws);
            if (e == SRM_OK) {
                check_invariants(&m);
                ++accepted;
            }
            assert_true(srm_error_string(e)[0] != '\0');
            free(ws);
        }
        free(mut);
        (void)accepted;
    }
}

/* Bytes set to 0x00, 0xFF and 0x80 at every position. */
static void test_byte_changes_never_crash(void **state)
{
    static const uint8_t values[3] = {0x00, 0xFF, 0x80};
    int i, k;
    (void)state;
    for (i = 0; i < g_count; ++i) {
        const vector *v = &g_vectors[i];
        uint8_t *mut = (uint8_t *)malloc(v->size);
        size_t pos;
        for (pos = 0; pos < v->size; ++pos)
            for (k = 0; k < 3; ++k) {
                srm_draco_mesh m;
                void *ws = NULL;
                memcpy(mut, v->data, v->size);
                mut[pos] = values[k];
                if (decode_copy(mut, v->size, &m, &ws) == SRM_OK) check_invariants(&m);
                free(ws);
            }
        free(mut);
    }
}

static void test_trailing_bytes_are_rejected(void **state)
{
    int i;
    (void)state;
    for (i = 0; i < g_count; ++i) {
        const vector *v = &g_vectors[i];
        uint8_t *longer;
        srm_draco_mesh m;
        if (v->error != 0) continue;
        longer = (uint8_t *)malloc(v->size + 1);
        memcpy(longer, v->data, v->size);
        longer[v->size] = 0;
        assert_int_equal(decode_copy(longer, v->size + 1, &m, NULL), SRM_E_TRAILING_BYTES);
        free(longer);
    }
}

static void test_workspace_size_is_exact_enough(void **state)
{
    const vector *v = &g_vectors[0];
    srm_draco_info info;
    srm_draco_mesh m;
    uint8_t *ws;
    size_t n;
    (void)state;
    assert_int_equal(v->error, 0);
    assert_int_equal(srm_draco_probe(v->data, v->size, &info), SRM_OK);
    n = srm_draco_workspace_size(&info);
    ws = (uint8_t *)malloc(n + 8);
    /* One byte short is refused up front. */
    assert_int_equal(srm_draco_decode(v->data, v->size, ws, n - 1, &m), SRM_E_WORKSPACE_TOO_SMALL);
    /* Any alignment works and gives the same result. */
    assert_int_equal(srm_draco_decode(v->data, v->size, ws + 1, n, &m), SRM_OK);
    assert_int_equal(crc32_words(m.positions, 3 * (size_t)m.info.num_points), v->crc_grid);
    assert_int_equal(srm_draco_decode(v->data, v->size, ws + 3, n, &m), SRM_OK);
    assert_int_equal(crc32_words(m.indices, 3 * (size_t)m.info.num_faces), v->crc_indices);
    free(ws);
}

static void test_bad_arguments(void **state)
{
    srm_draco_info info;
    srm_draco_mesh m;
    uint8_t ws[64];
    (void)state;
    assert_int_equal(srm_draco_probe(NULL, 10, &info), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_draco_probe(g_vectors[0].data, g_vectors[0].size, NULL), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_draco_decode(g_vectors[0].data, g_vectors[0].size, ws, sizeof ws, NULL),
                     SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_draco_decode(NULL, 5, ws, sizeof ws, &m), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_draco_probe(NULL, 0, &info), SRM_E_TRUNCATED);
    assert_int_equal(srm_draco_probe("DRA", 3, &info), SRM_E_TRUNCATED);
    assert_int_equal(srm_draco_probe("DRX", 3, &info), SRM_E_DRACO_MAGIC);
    assert_int_equal(srm_draco_probe("glTF....", 8, &info), SRM_E_DRACO_MAGIC);
    assert_int_equal(srm_draco_workspace_size(NULL), 0);
}

/* Hand-made streams for conditions libdraco's encoder never writes. */
static void test_hand_made_corruptions(void **state)
{
    /* Header for a sequential mesh, 1 face, 3 points, raw indices. */
    static const uint8_t head[] = {'D', 'R', 'A', 'C', 'O', 2, 2, 1, 0, 0, 0, 1, 3, 1};
    uint8_t s[64];
    srm_draco_mesh m;
    size_t n = sizeof head;
    (void)state;
    memcpy(s, head, n);
    /* An index equal to the point count. */
    s[n] = 0; s[n + 1] = 1; s[n + 2] = 3;
    assert_int_equal(decode_copy(s, n + 3, &m, NULL), SRM_E_CORRUPT);
    /* Connectivity method 2 does not exist. */
    s[n - 1] = 2;
    assert_int_equal(decode_copy(s, n, &m, NULL), SRM_E_CORRUPT);
    /* A 6-byte varint face count. */
    {
        static const uint8_t v6[] = {'D', 'R', 'A', 'C', 'O', 2, 2, 1, 0, 0, 0, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01};
        assert_int_equal(decode_copy(v6, sizeof v6, &m, NULL), SRM_E_CORRUPT);
    }
    /* Unknown geometry type and method. */
    memcpy(s, head, n);
    s[7] = 5;
    assert_int_equal(decode_copy(s, n, &m, NULL), SRM_E_CORRUPT);
    s[7] = 1;
    s[8] = 9;
    assert_int_equal(decode_copy(s, n, &m, NULL), SRM_E_CORRUPT);
}

static const vector *find_vector(const char *file)
{
    int i;
    for (i = 0; i < g_count; ++i)
        if (strcmp(g_vectors[i].file, file) == 0) return &g_vectors[i];
    fail_msg("no vector %s", file);
    return NULL;
}

/* The probe of an edgebreaker stream reads its counts; the workspace it
 * sizes is enough at any alignment and one byte less is refused. */
static void test_edgebreaker_probe_and_workspace(void **state)
{
    const vector *v = find_vector("eb-torus-valence.drc");
    srm_draco_info info;
    srm_draco_mesh m;
    uint8_t *ws;
    size_t n;
    (void)state;
    assert_int_equal(srm_draco_probe(v->data, v->size, &info), SRM_OK);
    assert_int_equal(info.method, 1);
    assert_int_equal(info.traversal, 2);
    assert_int_equal(info.num_faces, 120);
    assert_int_equal(info.num_encoded_vertices, 60);
    assert_int_equal(info.num_symbols, 119);
    assert_true(info.num_topology_splits > 0); /* a torus needs them */
    n = srm_draco_workspace_size(&info);
    ws = (uint8_t *)malloc(n + 8);
    assert_int_equal(srm_draco_decode(v->data, v->size, ws, n - 1, &m), SRM_E_WORKSPACE_TOO_SMALL);
    assert_int_equal(srm_draco_decode(v->data, v->size, ws + 3, n, &m), SRM_OK);
    assert_int_equal(m.info.num_points, v->points);
    assert_int_equal(m.info.sequencer, 0);
    assert_int_equal(crc32_words(m.indices, 3 * (size_t)m.info.num_faces), v->crc_indices);
    free(ws);
}

/* Edgebreaker counts that no encoder writes, patched into a valid stream
 * (header 11 bytes, then traversal, vertices, faces, attribute data,
 * symbols, split symbols, topology splits: one byte each here). */
static void test_edgebreaker_hand_made_corruptions(void **state)
{
    const vector *v = find_vector("eb-torus-valence.drc");
    uint8_t *s = (uint8_t *)malloc(v->size);
    srm_draco_mesh m;
    static const struct {
        size_t at;
        uint8_t value;
        srm_error e;
    } cases[] = {
        {11, 1, SRM_E_DRACO_METHOD},     /* predictive traversal */
        {11, 3, SRM_E_CORRUPT},          /* no such traversal */
        {14, 1, SRM_E_DRACO_ATTRIBUTES}, /* seams of a second attribute */
        {15, 0x79, SRM_E_CORRUPT},       /* more symbols than faces */
        {15, 0x10, SRM_E_CORRUPT},       /* too few symbols for the faces */
        {16, 0x78, SRM_E_CORRUPT},       /* more split symbols than symbols */
        {17, 0x79, SRM_E_CORRUPT},       /* more split events than faces */
        {12, 0x00, SRM_E_CORRUPT},       /* fewer vertices than the symbols make */
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        memcpy(s, v->data, v->size);
        s[cases[i].at] = cases[i].value;
        if (decode_copy(s, v->size, &m, NULL) != cases[i].e)
            fail_msg("byte %zu = 0x%02x: expected error %d", cases[i].at, cases[i].value, cases[i].e);
    }
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vectors_decode_to_their_hashes),
        cmocka_unit_test(test_every_prefix_is_an_error),
        cmocka_unit_test(test_bit_flips_never_crash),
        cmocka_unit_test(test_byte_changes_never_crash),
        cmocka_unit_test(test_trailing_bytes_are_rejected),
        cmocka_unit_test(test_workspace_size_is_exact_enough),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_hand_made_corruptions),
        cmocka_unit_test(test_edgebreaker_probe_and_workspace),
        cmocka_unit_test(test_edgebreaker_hand_made_corruptions),
    };
    return cmocka_run_group_tests(tests, load_vectors, free_vectors);
}
