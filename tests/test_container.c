/*
 * test_container.c - the container decoder against the frozen vectors in
 * spec/vectors/container (no encoder involved: this links libsrmesh only),
 * and against damage and truncation: every line of VECTORS (section 10 of
 * spec/container.md); every prefix of every head refused; every bit of
 * every head flipped caught; every bit of every later index part flipped
 * caught and the part not taken; random chunk bytes decoding safely; every
 * prefix of every file read front to back taking exactly its whole units.
 * Inputs sit in allocations of exactly their size so ASan sees any overread.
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
#define MAX_FILES 32
#define MAX_LINE 1024

/* ---- the files and their units ------------------------------------------ */

typedef struct unit {
    uint64_t offset, size;
    int part;
    uint32_t layer, segment;
} unit;

typedef struct vfile {
    char name[64];
    uint8_t *data;
    size_t size;
    srm_info info;
    unit *units; /* every unit after the head, in file order */
    size_t num_units;
    unit *parts; /* parts[j], j < layers; part 0 ends the head */
} vfile;

static vfile g_files[MAX_FILES];
static size_t g_num_files;

/* A copy of [p, p + n) in an allocation of exactly n bytes (1 if n is 0). */
static uint8_t *copy_of(const uint8_t *p, size_t n)
{
    uint8_t *c = (uint8_t *)malloc(n ? n : 1);
    assert_non_null(c);
    if (n) memcpy(c, p, n);
    return c;
}

/* Opens a decoder on a copy of the first `head` bytes of a file. */
static srm_error open_copy(const uint8_t *file, size_t head, uint32_t level, srm_decoder **dec, void **ws)
{
    srm_info info;
    uint8_t *copy = copy_of(file, head);
    srm_error e;
    *ws = NULL;
    *dec = NULL;
    e = srm_read_header(copy, head, &info);
    if (e == SRM_OK) {
        size_t n = srm_decoder_workspace_size(&info, level);
        if (n == 0 || n > ((size_t)64 << 20)) {
            free(copy);
            return SRM_E_LIMIT;
        }
        *ws = malloc(n);
        assert_non_null(*ws);
        e = srm_decoder_init(dec, *ws, n, copy, head, level);
    }
    free(copy);
    return e;
}

static srm_decoder *open_file(const vfile *f, uint32_t level, void **ws)
{
    srm_decoder *dec;
    assert_int_equal(open_copy(f->data, (size_t)f->info.head_size, level, &dec, ws), SRM_OK);
    return dec;
}

/* Feeds bytes [offset, offset + size) of the file from a copy of their own. */
static srm_error feed_range(srm_decoder *dec, const vfile *f, uint64_t offset, uint64_t size)
{
    uint8_t *copy = copy_of(f->data + offset, (size_t)size);
    const srm_error e = srm_decoder_feed(dec, offset, copy, (size_t)size);
    free(copy);
    return e;
}

static srm_status status_of(const srm_decoder *dec)
{
    srm_status st;
    assert_int_equal(srm_decoder_status(dec, &st), SRM_OK);
    return st;
}

/* Index parts until `parts` are held, each as a range of its own. */
static void feed_parts(srm_decoder *dec, const vfile *f, uint32_t parts)
{
    srm_status st;
    for (st = status_of(dec); st.parts_held < parts; st = status_of(dec))
        assert_int_equal(feed_range(dec, f, st.next_part_offset, st.next_part_size), SRM_OK);
}

static int by_offset(const void *a, const void *b)
{
    const unit *x = (const unit *)a, *y = (const unit *)b;
    return x->offset < y->offset ? -1 : x->offset > y->offset;
}

/* Reads a file and lists its units from its index parts. */
static void load(vfile *f, const char *name)
{
    char path[160];
    srm_decoder *dec;
    void *ws;
    srm_status st;
    uint32_t s, j, max_units;
    uint64_t at;
    size_t i;
    memset(f, 0, sizeof *f);
    snprintf(f->name, sizeof f->name, "%s", name);
    snprintf(path, sizeof path, DIR "%s", name);
    f->data = read_all(path, &f->size);
    if (!f->data) fail_msg("cannot read %s (run the tests from the project root)", path);
    assert_int_equal(srm_read_header(f->data, f->size, &f->info), SRM_OK);
    assert_int_equal(f->info.file_size, f->size);
    max_units = f->info.layers * (f->info.num_segments + 1);
    f->units = (unit *)calloc(max_units, sizeof(unit));
    f->parts = (unit *)calloc(f->info.layers, sizeof(unit));
    assert_non_null(f->units);
    assert_non_null(f->parts);
    dec = open_file(f, 0, &ws);
    f->parts[0].offset = f->info.header_size + f->info.base_size;
    f->parts[0].size = f->info.part0_size;
    f->parts[0].part = 1;
    for (st = status_of(dec); st.parts_held < f->info.layers; st = status_of(dec)) {
        unit *p = &f->parts[st.parts_held];
        p->offset = st.next_part_offset;
        p->size = st.next_part_size;
        p->part = 1;
        p->layer = st.parts_held;
        f->units[f->num_units++] = *p;
        assert_int_equal(feed_range(dec, f, p->offset, p->size), SRM_OK);
    }
    assert_int_equal(st.next_part_size, 0);
    for (s = 0; s < f->info.num_segments; ++s) {
        srm_segment_info g;
        assert_int_equal(srm_decoder_segment(dec, s, &g), SRM_OK);
        assert_true(g.num_chunks <= f->info.layers);
        for (j = 0; j < g.num_chunks; ++j) {
            uint32_t size;
            uint64_t offset;
            assert_int_equal(srm_decoder_chunk(dec, s, j, &size, &offset, NULL), SRM_OK);
            if (!size) continue;
            f->units[f->num_units].offset = offset;
            f->units[f->num_units].size = size;
            f->units[f->num_units].layer = j;
            f->units[f->num_units].segment = s;
            ++f->num_units;
        }
    }
    qsort(f->units, f->num_units, sizeof(unit), by_offset);
    /* Section 1: after the head, the units tile the file. */
    at = f->info.head_size;
    for (i = 0; i < f->num_units; ++i) {
        assert_int_equal(f->units[i].offset, at);
        at += f->units[i].size;
    }
    assert_int_equal(at, f->size);
    free(ws);
}

static const vfile *file_named(const char *name)
{
    size_t i;
    for (i = 0; i < g_num_files; ++i)
        if (!strcmp(g_files[i].name, name)) return &g_files[i];
    if (g_num_files == MAX_FILES) fail_msg("more than %d vector files", MAX_FILES);
    load(&g_files[g_num_files], name);
    return &g_files[g_num_files++];
}

/* The end of the whole units among the first n bytes (n >= the head). */
static uint64_t whole_units(const vfile *f, uint64_t n)
{
    uint64_t at = f->info.head_size;
    size_t i;
    for (i = 0; i < f->num_units && f->units[i].offset + f->units[i].size <= n; ++i)
        at = f->units[i].offset + f->units[i].size;
    return at;
}

static int setup(void **state)
{
    FILE *list = fopen(DIR "VECTORS", "r");
    char line[MAX_LINE];
    (void)state;
    if (!list) {
        fprintf(stderr, "cannot open " DIR "VECTORS (run the tests from the project root)\n");
        return -1;
    }
    while (fgets(line, sizeof line, list)) {
        char name[64];
        if (line[0] == '#' || sscanf(line, "%63s", name) != 1) continue;
        file_named(name);
    }
    fclose(list);
    return 0;
}

static int teardown(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        free(g_files[i].data);
        free(g_files[i].units);
        free(g_files[i].parts);
    }
    return 0;
}

/* ---- VECTORS -------------------------------------------------------------- */

/* Non-empty chunks held of a segment of n non-empty chunks. */
static uint32_t rule_chunks(const char *rule, uint32_t n)
{
    if (!strcmp(rule, "none")) return 0;
    if (!strcmp(rule, "first")) return n ? 1 : 0;
    if (!strcmp(rule, "half")) return (n + 1) / 2;
    return n;
}

/* first, half: every part, then each segment's first non-empty chunks,
 * segments from the last to the first (any order must do, 8.2). */
static void hold_chunks(srm_decoder *dec, const vfile *f, const char *rule)
{
    uint32_t s = f->info.num_segments;
    feed_parts(dec, f, f->info.layers);
    while (s-- > 0) {
        uint32_t n = 0, k, fed = 0;
        size_t i;
        for (i = 0; i < f->num_units; ++i) n += !f->units[i].part && f->units[i].segment == s;
        k = rule_chunks(rule, n);
        for (i = 0; i < f->num_units && fed < k; ++i)
            if (!f->units[i].part && f->units[i].segment == s) {
                assert_int_equal(feed_range(dec, f, f->units[i].offset, f->units[i].size), SRM_OK);
                ++fed;
            }
    }
}

/* Whether the first n bytes end inside a chunk (not inside a part). */
static int ends_in_chunk(const vfile *f, uint64_t n)
{
    const uint64_t at = whole_units(f, n);
    size_t i;
    for (i = 0; i < f->num_units; ++i)
        if (f->units[i].offset == at) return at < n && !f->units[i].part;
    return 0;
}

/* A front-to-back read of the first n bytes: it takes their whole units,
 * and keeps the start of the chunk it ends inside (8.2: the reference
 * library does). */
static void read_prefix(srm_decoder *dec, const vfile *f, uint64_t n)
{
    uint8_t *copy = copy_of(f->data, (size_t)n);
    uint64_t taken = 0;
    srm_status st;
    assert_true(n >= f->info.head_size && n <= f->size);
    assert_int_equal(srm_decoder_feed_stream(dec, 0, copy, (size_t)n, &taken), SRM_OK);
    free(copy);
    if (taken != whole_units(f, n))
        fail_msg("%s: a %llu-byte prefix takes %llu bytes", f->name, (unsigned long long)n, (unsigned long long)taken);
    st = status_of(dec);
    assert_int_equal(st.prefix_held, taken);
    assert_int_equal(st.bytes_held, taken);
    assert_int_equal(st.partial_bytes, ends_in_chunk(f, n) ? n - taken : 0);
}

/* prefix:N: the whole units among the first N bytes, fed as one range. */
static void hold_prefix(srm_decoder *dec, const vfile *f, uint64_t n)
{
    const uint64_t want = whole_units(f, n);
    assert_true(n >= f->info.head_size && n <= f->size);
    if (want > f->info.head_size)
        assert_int_equal(feed_range(dec, f, f->info.head_size, want - f->info.head_size), SRM_OK);
    assert_int_equal(status_of(dec).prefix_held, want);
}

/* feed:P:OFFSET+SIZE=ERROR,...: parts 0 .. P - 1 held, then each range fed
 * as whole units with the error it must give. */
static void hold_feed(srm_decoder *dec, const vfile *f, const char *spec, const char *line)
{
    char *end;
    const unsigned long parts = strtoul(spec, &end, 10);
    assert_true(*end == ':' && parts >= 1 && parts <= f->info.layers);
    feed_parts(dec, f, (uint32_t)parts);
    do {
        unsigned long long offset, size;
        long want;
        srm_error e;
        offset = strtoull(end + 1, &end, 10);
        assert_true(*end == '+');
        size = strtoull(end + 1, &end, 10);
        assert_true(*end == '=');
        want = strtol(end + 1, &end, 10);
        assert_true(*end == ',' || *end == '\0');
        assert_true(offset <= f->size && size <= f->size - offset);
        e = feed_range(dec, f, offset, size);
        if ((long)e != want) fail_msg("%s: range %llu+%llu gives %d, VECTORS says %ld", line, offset, size, e, want);
    } while (*end == ',');
}

typedef struct tally {
    int lines, none, first, half, all, prefix, stream, feed, refused;
} tally;

static void check_line(const char *line, tally *t)
{
    char name[64], rule[MAX_LINE];
    unsigned level, nv, nf, crc_grid, crc_idx;
    const vfile *f;
    srm_decoder *dec;
    srm_mesh m;
    void *ws;
    if (sscanf(line, "%63s %u %1023s %u %u %x %x", name, &level, rule, &nv, &nf, &crc_grid, &crc_idx) != 7)
        fail_msg("malformed line in VECTORS: %s", line);
    f = file_named(name);
    assert_true(level <= f->info.levels);
    dec = open_file(f, level, &ws);
    if (!strcmp(rule, "all")) {
        assert_int_equal(feed_range(dec, f, f->info.head_size, f->size - f->info.head_size), SRM_OK);
        assert_int_equal(status_of(dec).prefix_held, f->size);
        ++t->all;
    } else if (!strcmp(rule, "first") || !strcmp(rule, "half")) {
        hold_chunks(dec, f, rule);
        ++*(!strcmp(rule, "first") ? &t->first : &t->half);
    } else if (!strncmp(rule, "prefix:", 7)) {
        hold_prefix(dec, f, strtoull(rule + 7, NULL, 10));
        ++t->prefix;
    } else if (!strncmp(rule, "stream:", 7)) {
        read_prefix(dec, f, strtoull(rule + 7, NULL, 10));
        ++t->stream;
    } else if (!strncmp(rule, "feed:", 5)) {
        hold_feed(dec, f, rule + 5, line);
        if (strstr(rule, "=43")) ++t->refused;
        ++t->feed;
    } else if (!strcmp(rule, "none")) {
        ++t->none;
    } else {
        fail_msg("unknown rule in VECTORS: %s", line);
    }
    assert_int_equal(srm_decoder_reconstruct(dec, &m), SRM_OK);
    assert_int_equal(m.level, level);
    if (m.num_vertices != nv || m.num_faces != nf)
        fail_msg("%s: %u vertices, %u faces", line, m.num_vertices, m.num_faces);
    if (crc32_words(m.grid_positions, 3 * (size_t)nv) != crc_grid)
        fail_msg("%s: grid CRC %08x", line, crc32_words(m.grid_positions, 3 * (size_t)nv));
    if (crc32_words(m.indices, 3 * (size_t)nf) != crc_idx)
        fail_msg("%s: index CRC %08x", line, crc32_words(m.indices, 3 * (size_t)nf));
    free(ws);
    ++t->lines;
}

static void test_vectors_decode_to_their_hashes(void **state)
{
    FILE *list = fopen(DIR "VECTORS", "r");
    char line[MAX_LINE];
    tally t;
    (void)state;
    memset(&t, 0, sizeof t);
    assert_non_null(list);
    while (fgets(line, sizeof line, list)) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0') continue;
        check_line(line, &t);
    }
    fclose(list);
    /* Section 10's table: at least 8 files, every rule, refusals. */
    assert_true(g_num_files >= 8);
    assert_true(t.none >= (int)g_num_files && t.first >= (int)g_num_files && t.half >= (int)g_num_files);
    assert_true(t.all >= 2 * (int)g_num_files);
    assert_true(t.prefix >= 8 * (int)g_num_files && t.stream >= (int)g_num_files);
    assert_true(t.feed >= 5 * (int)g_num_files && t.refused >= 3 * (int)g_num_files);
}

/* ---- damage and truncation ------------------------------------------------ */

/* Every prefix of a head is too short: SRM_E_TRUNCATED (2, 8.1). */
static void test_every_head_prefix_is_refused(void **state)
{
    size_t i, n;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        const vfile *f = &g_files[i];
        for (n = 0; n < f->info.head_size; ++n) {
            srm_decoder *dec;
            void *ws;
            const srm_error e = open_copy(f->data, n, f->info.levels, &dec, &ws);
            if (e != SRM_E_TRUNCATED) fail_msg("%s: a %zu-byte head gives %d", f->name, n, e);
            free(ws);
        }
    }
}

/* Every bit of a head flipped: the magic is SRM_E_MAGIC; another header
 * byte is the header CRC's (or, where the flip reshapes a varint, a varint
 * that runs too long or past the bytes); the base mesh and part 0 are part
 * 0's CRC (3.1), checked before either is read. */
static void test_head_bit_flips_are_caught(void **state)
{
    size_t i, bit;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        const vfile *f = &g_files[i];
        uint8_t *data = copy_of(f->data, f->size);
        for (bit = 0; bit < 8 * (size_t)f->info.head_size; ++bit) {
            const size_t byte = bit / 8;
            srm_decoder *dec;
            void *ws;
            srm_error e;
            data[byte] ^= (uint8_t)(1u << (bit % 8));
            e = open_copy(data, (size_t)f->info.head_size, f->info.levels, &dec, &ws);
            data[byte] ^= (uint8_t)(1u << (bit % 8));
            free(ws);
            if (byte < 4 ? e != SRM_E_MAGIC
                : byte < 12 || byte >= f->info.header_size - 4 ? e != SRM_E_CRC
                : e != SRM_E_CRC && e != SRM_E_CORRUPT && e != SRM_E_TRUNCATED)
                fail_msg("%s: bit %zu (byte %zu) flipped gives %d", f->name, bit, byte, e);
        }
        free(data);
    }
}

/* Every bit of every later index part flipped: the part's check byte, the
 * low byte of its CRC-32 (3.1), refuses it (SRM_E_CRC), and the decoder
 * stays as it was (3.4) and takes the intact part after. A single flipped
 * bit changes the CRC-32; its low byte is unchanged only where the CRC of
 * that one-bit pattern has a zero low byte, and then the part's sizes
 * still have to agree with the parts before it (else SRM_E_CORRUPT). */
static void test_part_bit_flips_are_caught(void **state)
{
    size_t i, flips = 0, by_crc = 0;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        const vfile *f = &g_files[i];
        void *ws;
        srm_decoder *dec = open_file(f, f->info.levels, &ws);
        uint32_t j, k;
        for (j = 1; j < f->info.layers; ++j) {
            const unit *p = &f->parts[j];
            uint8_t *copy = copy_of(f->data + p->offset, (size_t)p->size);
            const srm_status before = status_of(dec);
            size_t bit;
            for (bit = 0; bit < 8 * (size_t)p->size; ++bit) {
                srm_status after;
                srm_error e;
                copy[bit / 8] ^= (uint8_t)(1u << (bit % 8));
                e = srm_decoder_feed(dec, p->offset, copy, (size_t)p->size);
                copy[bit / 8] ^= (uint8_t)(1u << (bit % 8));
                ++flips;
                after = status_of(dec);
                if (e == SRM_OK) {
                    /* Another valid part: taken. Start again from the intact ones. */
                    assert_int_equal(after.parts_held, j + 1);
                    free(ws);
                    dec = open_file(f, f->info.levels, &ws);
                    for (k = 1; k < j; ++k)
                        assert_int_equal(srm_decoder_feed(dec, f->parts[k].offset, f->data + f->parts[k].offset,
                                                          (size_t)f->parts[k].size),
                                         SRM_OK);
                    continue;
                }
                if (e != SRM_E_CRC && e != SRM_E_CORRUPT)
                    fail_msg("%s: part %u, bit %zu flipped gives %d", f->name, j, bit, e);
                by_crc += e == SRM_E_CRC;
                assert_int_equal(after.parts_held, before.parts_held);
                assert_int_equal(after.next_part_offset, before.next_part_offset);
                assert_int_equal(after.next_part_size, before.next_part_size);
                assert_int_equal(after.bytes_held, before.bytes_held);
            }
            assert_int_equal(srm_decoder_feed(dec, p->offset, copy, (size_t)p->size), SRM_OK);
            assert_int_equal(status_of(dec).parts_held, j + 1);
            free(copy);
        }
        free(ws);
    }
    printf("later index parts: %zu of %zu bit flips refused by the check byte\n", by_crc, flips);
    if (by_crc * 100 < flips * 99) fail_msg("only %zu of %zu bit flips refused by the check byte", by_crc, flips);
}

/* Chunk bytes are not protected by a CRC: any bytes decode, or give
 * SRM_E_CORRUPT (a top plane above 30), and stay inside the clamp. */
static void test_chunk_damage_decodes_safely(void **state)
{
    size_t i, k, u;
    unsigned seed = 12345;
    int trial;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        const vfile *f = &g_files[i];
        for (trial = 0; trial < 12; ++trial) {
            uint8_t *copy = copy_of(f->data, f->size);
            vfile g = *f;
            srm_decoder *dec;
            srm_mesh m;
            void *ws;
            srm_error e;
            for (u = 0; u < f->num_units; ++u) {
                if (f->units[u].part) continue;
                for (k = (size_t)f->units[u].offset; k < f->units[u].offset + f->units[u].size; ++k) {
                    seed = seed * 1103515245u + 12345u;
                    if (trial < 4 || (seed >> 16) % 16 == 0) copy[k] = (uint8_t)(seed >> 16);
                }
            }
            g.data = copy;
            dec = open_file(&g, f->info.levels, &ws);
            assert_int_equal(feed_range(dec, &g, f->info.head_size, f->size - f->info.head_size), SRM_OK);
            e = srm_decoder_reconstruct(dec, &m);
            assert_true(e == SRM_OK || e == SRM_E_CORRUPT);
            if (e == SRM_OK) {
                for (k = 0; k < 3 * (size_t)m.num_faces; ++k) assert_true(m.indices[k] < m.num_vertices);
                for (k = 0; k < 3 * (size_t)m.num_vertices; ++k)
                    assert_true(m.grid_positions[k] >= -(1 << 29) && m.grid_positions[k] <= (1 << 29));
            }
            free(ws);
            free(copy);
        }
    }
}

/* Every prefix of every file read front to back (8.2): it decodes, takes
 * exactly its whole units, prefix_held says so, the start of a chunk it
 * ends inside is kept (not held), and the rest of the file fed after it
 * completes the file. Shorter than the head, the bytes are
 * the head's: taken and skipped. Each prefix starts from a decoder just
 * set up: a copy of the workspace right after srm_decoder_init, put back
 * in place (the decoder lives in its workspace alone, and keeps no pointer
 * to the head). */
static void test_every_prefix_reads_front_to_back(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < g_num_files; ++i) {
        const vfile *f = &g_files[i];
        const uint32_t level = 1; /* SPIHT decodes every held chunk whatever the level */
        const size_t ws_size = srm_decoder_workspace_size(&f->info, level);
        uint64_t n;
        void *ws;
        srm_decoder *dec = open_file(f, level, &ws);
        uint8_t *fresh = copy_of((const uint8_t *)ws, ws_size);
        for (n = 0; n < f->info.head_size; ++n) {
            uint8_t *copy = copy_of(f->data, (size_t)n);
            uint64_t taken = 0;
            assert_int_equal(srm_decoder_feed_stream(dec, 0, copy, (size_t)n, &taken), SRM_OK);
            assert_int_equal(taken, n);
            assert_int_equal(status_of(dec).prefix_held, f->info.head_size);
            assert_int_equal(status_of(dec).bytes_held, f->info.head_size);
            free(copy);
        }
        for (n = f->info.head_size; n <= f->size; ++n) {
            const uint64_t taken = whole_units(f, n);
            uint8_t *rest;
            uint64_t more = 0;
            srm_mesh m;
            srm_status st;
            memcpy(ws, fresh, ws_size);
            read_prefix(dec, f, n);
            assert_int_equal(srm_decoder_reconstruct(dec, &m), SRM_OK);
            assert_int_equal(m.num_vertices, srm_level_vertices(&f->info, level));
            rest = copy_of(f->data + taken, (size_t)(f->size - taken));
            assert_int_equal(srm_decoder_feed_stream(dec, taken, rest, (size_t)(f->size - taken), &more), SRM_OK);
            free(rest);
            assert_int_equal(more, f->size - taken);
            st = status_of(dec);
            assert_int_equal(st.prefix_held, f->size);
            assert_int_equal(st.bytes_held, f->size);
            assert_int_equal(st.parts_held, f->info.layers);
            assert_int_equal(st.partial_bytes, 0);
        }
        free(fresh);
        free(ws);
    }
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vectors_decode_to_their_hashes),
        cmocka_unit_test(test_every_head_prefix_is_refused),
        cmocka_unit_test(test_head_bit_flips_are_caught),
        cmocka_unit_test(test_part_bit_flips_are_caught),
        cmocka_unit_test(test_chunk_damage_decodes_safely),
        cmocka_unit_test(test_every_prefix_reads_front_to_back),
    };
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    return cmocka_run_group_tests(tests, setup, teardown);
}
