/*
 * test_container.c - the container decoder against the frozen vectors in
 * spec/vectors/container (no encoder involved), and against damage: every
 * prefix of a head, every bit of a head flipped, random chunk bytes. Inputs
 * sit in allocations of exactly their size so ASan sees any overread.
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

#define DIR "spec/vectors/container/"

static uint32_t rule_chunks(const char *rule, uint32_t n)
{
    if (!strcmp(rule, "none")) return 0;
    if (!strcmp(rule, "first")) return n ? 1 : 0;
    if (!strcmp(rule, "half")) return (n + 1) / 2;
    return n;
}

/* Opens a decoder on a copy of the first `head` bytes of file. */
static srm_error open_copy(const uint8_t *file, size_t head, uint32_t level, srm_decoder **dec, void **ws)
{
    srm_info info;
    uint8_t *copy = (uint8_t *)malloc(head ? head : 1);
    srm_error e;
    memcpy(copy, file, head);
    *ws = NULL;
    e = srm_read_header(copy, head, &info);
    if (e == SRM_OK) {
        size_t n = srm_decoder_workspace_size(&info, level);
        if (n == 0 || n > ((size_t)64 << 20)) {
            free(copy);
            return SRM_E_LIMIT;
        }
        *ws = malloc(n);
        e = srm_decoder_init(dec, *ws, n, copy, head, level);
    }
    free(copy);
    return e;
}

static void test_vectors_decode_to_their_hashes(void **state)
{
    FILE *f = fopen(DIR "VECTORS", "r");
    char line[256];
    int lines = 0;
    (void)state;
    assert_non_null(f);
    while (fgets(line, sizeof line, f)) {
        char file[64], rule[16], path[128];
        unsigned level, nv, nf, crc_grid, crc_idx, k;
        uint8_t *data;
        size_t size;
        srm_info info;
        srm_decoder *dec;
        srm_mesh m;
        void *ws;
        if (line[0] == '#') continue;
        assert_int_equal(sscanf(line, "%63s %u %15s %u %u %x %x", file, &level, rule, &nv, &nf, &crc_grid, &crc_idx), 7);
        snprintf(path, sizeof path, DIR "%s", file);
        data = read_all(path, &size);
        assert_non_null(data);
        assert_int_equal(srm_read_header(data, size, &info), SRM_OK);
        assert_int_equal(info.file_size, size);
        assert_int_equal(open_copy(data, (size_t)info.head_size, level, &dec, &ws), SRM_OK);
        for (k = 0; k < info.num_trees; ++k) {
            srm_tree_info t;
            uint32_t j, want, sz;
            uint64_t bytes = 0;
            assert_int_equal(srm_decoder_tree(dec, k, &t), SRM_OK);
            want = rule_chunks(rule, t.num_chunks);
            for (j = 0; j < want; ++j) {
                assert_int_equal(srm_decoder_chunk(dec, k, j, &sz, NULL, NULL), SRM_OK);
                bytes += sz;
            }
            if (bytes) assert_int_equal(srm_decoder_feed(dec, t.offset, data + t.offset, (size_t)bytes), SRM_OK);
        }
        assert_int_equal(srm_decoder_reconstruct(dec, &m), SRM_OK);
        assert_int_equal(m.num_vertices, nv);
        assert_int_equal(m.num_faces, nf);
        if (crc32_words(m.grid_positions, 3 * (size_t)nv) != crc_grid)
            fail_msg("%s level %u %s: grid CRC %08x, VECTORS says %08x", file, level, rule,
                     crc32_words(m.grid_positions, 3 * (size_t)nv), crc_grid);
        assert_int_equal(crc32_words(m.indices, 3 * (size_t)nf), crc_idx);
        free(ws);
        free(data);
        ++lines;
    }
    fclose(f);
    assert_true(lines >= 12);
}

static void test_every_head_prefix_is_refused(void **state)
{
    size_t size, n;
    uint8_t *data = read_all(DIR "torus-unscaled.srm", &size);
    srm_info info;
    (void)state;
    assert_non_null(data);
    assert_int_equal(srm_read_header(data, size, &info), SRM_OK);
    for (n = 0; n < info.head_size; ++n) {
        srm_decoder *dec;
        void *ws;
        if (open_copy(data, n, info.levels, &dec, &ws) == SRM_OK) fail_msg("a %zu-byte head was accepted", n);
        free(ws);
    }
    free(data);
}

static void test_head_bit_flips_are_caught(void **state)
{
    size_t size, bit;
    uint8_t *data = read_all(DIR "torus-unscaled.srm", &size);
    srm_info info;
    (void)state;
    assert_non_null(data);
    assert_int_equal(srm_read_header(data, size, &info), SRM_OK);
    for (bit = 0; bit < 8 * (size_t)info.head_size; ++bit) {
        srm_decoder *dec;
        void *ws;
        srm_error e;
        data[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        e = open_copy(data, (size_t)info.head_size, info.levels, &dec, &ws);
        data[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        free(ws);
        if (e == SRM_OK) fail_msg("bit %zu flipped went unnoticed", bit);
        assert_true(srm_error_string(e)[0] != '\0');
    }
    free(data);
}

/* Chunk bytes are not protected by a CRC: any bytes must decode safely. */
static void test_stream_damage_decodes_safely(void **state)
{
    size_t size, i;
    uint8_t *data = read_all(DIR "field-boundary.srm", &size);
    srm_info info;
    unsigned seed = 12345;
    int trial;
    (void)state;
    assert_non_null(data);
    assert_int_equal(srm_read_header(data, size, &info), SRM_OK);
    for (trial = 0; trial < 40; ++trial) {
        uint8_t *copy = (uint8_t *)malloc(size);
        srm_decoder *dec;
        srm_mesh m;
        void *ws;
        srm_error e;
        memcpy(copy, data, size);
        for (i = (size_t)info.head_size; i < size; ++i) {
            seed = seed * 1103515245u + 12345u;
            if (trial < 20 || (seed >> 16) % 16 == 0) copy[i] = (uint8_t)(seed >> 16);
        }
        assert_int_equal(open_copy(copy, (size_t)info.head_size, info.levels, &dec, &ws), SRM_OK);
        assert_int_equal(srm_decoder_feed(dec, info.head_size, copy + info.head_size, info.streams_size), SRM_OK);
        e = srm_decoder_reconstruct(dec, &m);
        assert_true(e == SRM_OK || e == SRM_E_CORRUPT);
        if (e == SRM_OK)
            for (i = 0; i < 3 * (size_t)m.num_faces; ++i) assert_true(m.indices[i] < m.num_vertices);
        free(ws);
        free(copy);
    }
    free(data);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vectors_decode_to_their_hashes),
        cmocka_unit_test(test_every_head_prefix_is_refused),
        cmocka_unit_test(test_head_bit_flips_are_caught),
        cmocka_unit_test(test_stream_damage_decodes_safely),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
