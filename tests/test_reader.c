/*
 * test_reader.c - the building blocks: bounds-checked reader, LEB128,
 * CRC-32, workspace arithmetic, grid conversion and error names.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "../lib/src/arena.h"
#include "../lib/src/reader.h"
#include "srmesh.h"

static void test_fixed_width_little_endian(void **state)
{
    static const uint8_t b[] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0xFF};
    srm_rd r;
    uint8_t u8;
    uint16_t u16;
    uint32_t u32;
    uint64_t u64;
    int8_t i8;
    (void)state;
    srm_rd_init(&r, b, sizeof b);
    assert_int_equal(srm_rd_u16(&r, &u16), SRM_OK);
    assert_int_equal(u16, 0x0201);
    assert_int_equal(srm_rd_u32(&r, &u32), SRM_OK);
    assert_int_equal(u32, 0x06050403u);
    assert_int_equal(srm_rd_u8(&r, &u8), SRM_OK);
    assert_int_equal(u8, 7);
    assert_int_equal(srm_rd_left(&r), 2);
    /* A failed read leaves the position alone. */
    assert_int_equal(srm_rd_u32(&r, &u32), SRM_E_TRUNCATED);
    assert_int_equal(srm_rd_left(&r), 2);
    assert_int_equal(srm_rd_skip(&r, 1), SRM_OK);
    assert_int_equal(srm_rd_i8(&r, &i8), SRM_OK);
    assert_int_equal(i8, -1);
    assert_int_equal(srm_rd_u8(&r, &u8), SRM_E_TRUNCATED);
    srm_rd_init(&r, b, 8);
    assert_int_equal(srm_rd_u64(&r, &u64), SRM_OK);
    assert_true(u64 == 0x0807060504030201ull);
    assert_int_equal(srm_rd_skip(&r, 1), SRM_E_TRUNCATED);
}

static void test_signed_and_float(void **state)
{
    static const uint8_t b[] = {0xFF, 0xFF, 0xFF, 0xFF, 0x00, 0x00, 0x00, 0x80,
                                0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x7F};
    srm_rd r;
    int32_t i;
    float f;
    (void)state;
    srm_rd_init(&r, b, sizeof b);
    assert_int_equal(srm_rd_i32(&r, &i), SRM_OK);
    assert_int_equal(i, -1);
    assert_int_equal(srm_rd_i32(&r, &i), SRM_OK);
    assert_true(i == INT32_MIN);
    assert_int_equal(srm_rd_f32(&r, &f), SRM_OK);
    assert_true(f == 1.0f);
    assert_true(srm_f32_is_finite(f));
    assert_int_equal(srm_rd_f32(&r, &f), SRM_OK);
    assert_false(srm_f32_is_finite(f)); /* +infinity */
    assert_int_equal(srm_u32_to_i32(0x7FFFFFFFu), INT32_MAX);
    assert_int_equal(srm_u32_to_i32(0xFFFFFFFEu), -2);
}

static srm_error var32(const uint8_t *b, size_t n, uint32_t *v, size_t *used)
{
    srm_rd r;
    srm_error e;
    srm_rd_init(&r, b, n);
    e = srm_rd_var32(&r, v);
    *used = r.pos;
    return e;
}

static void test_leb128(void **state)
{
    static const uint8_t zero[] = {0x00}, b127[] = {0x7F}, b128[] = {0x80, 0x01},
                         b300[] = {0xAC, 0x02}, max32[] = {0xFF, 0xFF, 0xFF, 0xFF, 0x0F},
                         over32[] = {0xFF, 0xFF, 0xFF, 0xFF, 0x1F},
                         long6[] = {0x80, 0x80, 0x80, 0x80, 0x80, 0x00}, cut[] = {0x80, 0x80},
                         padded[] = {0x81, 0x80, 0x00};
    static const uint8_t max64[] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01},
                         over64[] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x02};
    uint32_t v;
    uint64_t v64;
    size_t used;
    srm_rd r;
    (void)state;
    assert_int_equal(var32(zero, 1, &v, &used), SRM_OK);
    assert_int_equal(v, 0);
    assert_int_equal(var32(b127, 1, &v, &used), SRM_OK);
    assert_int_equal(v, 127);
    assert_int_equal(var32(b128, 2, &v, &used), SRM_OK);
    assert_int_equal(v, 128);
    assert_int_equal(used, 2);
    assert_int_equal(var32(b300, 2, &v, &used), SRM_OK);
    assert_int_equal(v, 300);
    assert_int_equal(var32(max32, 5, &v, &used), SRM_OK);
    assert_true(v == 0xFFFFFFFFu);
    assert_int_equal(var32(over32, 5, &v, &used), SRM_E_CORRUPT);
    assert_int_equal(var32(long6, 6, &v, &used), SRM_E_CORRUPT);
    assert_int_equal(var32(cut, 2, &v, &used), SRM_E_TRUNCATED);
    assert_int_equal(used, 0);
    /* Non-minimal encodings are accepted, as libdraco does. */
    assert_int_equal(var32(padded, 3, &v, &used), SRM_OK);
    assert_int_equal(v, 1);
    srm_rd_init(&r, max64, sizeof max64);
    assert_int_equal(srm_rd_var64(&r, &v64), SRM_OK);
    assert_true(v64 == UINT64_MAX);
    srm_rd_init(&r, over64, sizeof over64);
    assert_int_equal(srm_rd_var64(&r, &v64), SRM_E_CORRUPT);
}

static void test_uint_n(void **state)
{
    static const uint8_t b[] = {0x11, 0x22, 0x33, 0x44};
    srm_rd r;
    uint32_t v;
    (void)state;
    srm_rd_init(&r, b, sizeof b);
    assert_int_equal(srm_rd_uint_n(&r, 3, &v), SRM_OK);
    assert_int_equal(v, 0x332211);
    assert_int_equal(srm_rd_uint_n(&r, 2, &v), SRM_E_TRUNCATED);
    assert_int_equal(srm_rd_uint_n(&r, 0, &v), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_rd_uint_n(&r, 5, &v), SRM_E_INVALID_ARGUMENT);
}

static void test_crc32(void **state)
{
    (void)state;
    /* The standard check value of CRC-32/ISO-HDLC. */
    assert_int_equal(srm_crc32(0, "123456789", 9), 0xCBF43926u);
    assert_int_equal(srm_crc32(0, "", 0), 0);
    /* Continuing a CRC equals computing it at once. */
    assert_int_equal(srm_crc32(srm_crc32(0, "1234", 4), "56789", 5), 0xCBF43926u);
}

static void test_arena(void **state)
{
    uint8_t mem[64];
    srm_arena a;
    void *p, *q;
    size_t mark;
    (void)state;
    assert_int_equal(srm_arena_init(&a, mem + 1, 40), SRM_OK);
    p = srm_arena_alloc(&a, 3);
    assert_non_null(p);
    assert_int_equal((uintptr_t)p % SRM_ALIGN, 0);
    mark = srm_arena_mark(&a);
    q = srm_arena_alloc(&a, 8);
    assert_int_equal((uint8_t *)q - (uint8_t *)p, 8);
    assert_null(srm_arena_alloc(&a, 64));
    assert_null(srm_arena_alloc(&a, (size_t)-1));
    srm_arena_reset(&a, mark);
    assert_ptr_equal(srm_arena_alloc(&a, 1), q);
    assert_int_equal(srm_arena_init(&a, NULL, 8), SRM_E_INVALID_ARGUMENT);
    /* Size arithmetic saturates to 0 on overflow and keeps a 0 sticky. */
    assert_int_equal(srm_ws_array((size_t)-1 / 2, 4), 0);
    assert_int_equal(srm_ws_array(3, 4), 16);
    assert_int_equal(srm_ws_add((size_t)-1, 2), 0);
    assert_int_equal(srm_ws_add(0, 8), 0);
    assert_int_equal(srm_ws_add(8, 8), 16);
}

static void test_grid_to_float(void **state)
{
    srm_grid g;
    int32_t q[6] = {0, 1023, 512, 1, 2, 3}, q4[6];
    float f[6], f4[6];
    int i;
    (void)state;
    g.origin[0] = -1.0f;
    g.origin[1] = 0.5f;
    g.origin[2] = 10.0f;
    g.range = 2.0f;
    g.bits = 10;
    g.shift = 0;
    srm_grid_to_float(&g, q, 2, f);
    assert_true(f[0] == -1.0f);
    assert_true(f[1] == 0.5f + 2.0f); /* top of the grid is origin + range */
    assert_true(f[2] == 512.0f * (2.0f / 1023.0f) + 10.0f);
    assert_true(f[3] == -1.0f + 2.0f / 1023.0f);
    /* Two bits past the base's: its points, times 4, give the same floats,
     * and one step is a quarter of the base's. */
    g.bits = 12;
    g.shift = 2;
    for (i = 0; i < 6; ++i) q4[i] = 4 * q[i];
    srm_grid_to_float(&g, q4, 2, f4);
    for (i = 0; i < 6; ++i) assert_true(f4[i] == f[i]);
    q4[0] = 1;
    srm_grid_to_float(&g, q4, 1, f4);
    assert_true(f4[0] == -1.0f + 2.0f / 1023.0f * 0.25f);
}

static void test_error_strings(void **state)
{
    static const srm_error all[] = {
        SRM_OK, SRM_E_TRUNCATED, SRM_E_CORRUPT, SRM_E_TRAILING_BYTES, SRM_E_WORKSPACE_TOO_SMALL,
        SRM_E_INVALID_ARGUMENT, SRM_E_LIMIT, SRM_E_DRACO_MAGIC, SRM_E_DRACO_VERSION,
        SRM_E_DRACO_GEOMETRY, SRM_E_DRACO_METHOD, SRM_E_DRACO_METADATA, SRM_E_DRACO_ATTRIBUTES,
        SRM_E_DRACO_ATTRIBUTE_TYPE, SRM_E_DRACO_ATTRIBUTE_CODING, SRM_E_DRACO_PREDICTION,
        SRM_E_DRACO_TRANSFORM, SRM_E_DRACO_QUANTIZATION, SRM_E_MAGIC, SRM_E_VERSION, SRM_E_CRC,
        SRM_E_CHUNK_ORDER, SRM_E_BASE_TOPOLOGY};
    const size_t n = sizeof all / sizeof all[0];
    const char *unknown = srm_error_string((srm_error)99);
    size_t i, j;
    (void)state;
    /* Values are pinned: a change here breaks every client. */
    assert_int_equal(SRM_E_CORRUPT, 2);
    assert_int_equal(SRM_E_DRACO_MAGIC, 20);
    assert_int_equal(SRM_E_DRACO_QUANTIZATION, 30);
    assert_non_null(unknown);
    for (i = 0; i < n; ++i) {
        const char *s = srm_error_string(all[i]);
        assert_non_null(s);
        assert_true(strlen(s) > 5);
        assert_string_not_equal(s, unknown);
        for (j = 0; j < i; ++j) assert_string_not_equal(s, srm_error_string(all[j]));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fixed_width_little_endian),
        cmocka_unit_test(test_signed_and_float),
        cmocka_unit_test(test_leb128),
        cmocka_unit_test(test_uint_n),
        cmocka_unit_test(test_crc32),
        cmocka_unit_test(test_arena),
        cmocka_unit_test(test_grid_to_float),
        cmocka_unit_test(test_error_strings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
