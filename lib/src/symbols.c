/*
 * symbols.c - rANS symbol decoding of the Draco profile (see symbols.h).
 *
 * libdraco looks symbols up in a table of 2^precision entries (up to 4 MiB).
 * We keep only the symbols with non-zero probability, sorted by cumulative
 * probability (a valid stream has at most one such symbol per decoded value,
 * so this is bounded by the output size), plus at most 2^12 buckets that
 * say where each 1/2^k of the probability range starts; a lookup is then a
 * binary search inside one bucket, usually over one or two entries.
 */
#include "symbols.h"

#define RANS_IO_BASE 256u
#define TAG_PRECISION_BITS 12u /* libdraco's RAnsSymbolDecoder<5> */
#define MAX_TAG_BITS 32u
#define MAX_BUCKET_BITS 12u

typedef struct rans_entry {
    uint32_t cum;    /* cumulative probability of the symbols before it */
    uint32_t symbol; /* symbol value */
} rans_entry;

typedef struct rans_dec {
    const uint8_t *buf;
    size_t offset;      /* bytes of buf not yet consumed (read backwards) */
    uint32_t state;
    uint32_t l_base;    /* 4 * precision */
    uint32_t bits;      /* log2(precision) */
    const rans_entry *tab;
    uint32_t n;         /* entries in tab */
    const uint32_t *bucket; /* bucket[b]: entry holding b << bucket_shift */
    uint32_t bucket_shift;
    uint32_t num_buckets;
} rans_dec;

static uint32_t min_u32(uint32_t a, uint32_t b) { return a < b ? a : b; }

/* Bucket bits for a table of at most cap entries: about one entry a bucket,
 * never more than the precision, never more than 2^MAX_BUCKET_BITS. */
static uint32_t bucket_bits(uint32_t precision_bits, uint32_t cap)
{
    uint32_t k = 0;
    while (k < MAX_BUCKET_BITS && k < precision_bits && (1u << k) < cap) ++k;
    return k;
}

/* Reads a probability table of the form libdraco writes: for each symbol a
 * byte whose low 2 bits are either 0..2 extra bytes of probability or 3 for
 * a run of (byte >> 2) + 1 zero-probability symbols. */
static srm_error read_table(srm_rd *r, uint32_t bits, uint32_t cap,
                            srm_arena *ws, rans_dec *d)
{
    const uint32_t precision = 1u << bits;
    uint32_t num_symbols, i, cum = 0, n = 0;
    rans_entry *tab;
    srm_error e = srm_rd_var32(r, &num_symbols);
    if (e) return e;
    /* libdraco's sanity bound: one byte can describe at most 64 symbols. */
    if (num_symbols / 64 > srm_rd_left(r)) return SRM_E_TRUNCATED;
    if (cap == 0) cap = 1;
    tab = (rans_entry *)srm_arena_alloc(ws, (size_t)cap * sizeof *tab);
    if (!tab) return SRM_E_WORKSPACE_TOO_SMALL;
    for (i = 0; i < num_symbols; ++i) {
        uint8_t b;
        uint32_t prob, token, k;
        if ((e = srm_rd_u8(r, &b)) != SRM_OK) return e;
        token = b & 3u;
        if (token == 3) {
            uint32_t run = (uint32_t)(b >> 2);
            if (run >= num_symbols - i) return SRM_E_CORRUPT;
            i += run;
            continue;
        }
        prob = (uint32_t)(b >> 2);
        for (k = 0; k < token; ++k) {
            uint8_t eb;
            if ((e = srm_rd_u8(r, &eb)) != SRM_OK) return e;
            prob |= (uint32_t)eb << (8 * (k + 1) - 2);
        }
        if (prob == 0) continue;
        if (prob > precision - cum) return SRM_E_CORRUPT;
        if (n == cap) return SRM_E_LIMIT; /* more symbols than values */
        tab[n].cum = cum;
        tab[n].symbol = i;
        ++n;
        cum += prob;
    }
    if (n == 0 || cum != precision) return SRM_E_CORRUPT;
    d->tab = tab;
    d->n = n;
    d->bits = bits;
    d->l_base = 4u * precision;
    {
        const uint32_t k = bucket_bits(bits, cap);
        uint32_t *bucket = (uint32_t *)srm_arena_alloc(ws, sizeof(uint32_t) << k);
        uint32_t b, entry = 0;
        if (!bucket) return SRM_E_WORKSPACE_TOO_SMALL;
        d->bucket_shift = bits - k;
        d->num_buckets = 1u << k;
        for (b = 0; b < d->num_buckets; ++b) {
            const uint32_t start = b << d->bucket_shift;
            while (entry + 1 < n && tab[entry + 1].cum <= start) ++entry;
            bucket[b] = entry;
        }
        d->bucket = bucket;
    }
    return SRM_OK;
}

/* Reads the byte count of the rANS data and the initial state from its last
 * 1 to 4 bytes (the top two bits of the last byte give the count). */
static srm_error start_rans(srm_rd *r, rans_dec *d)
{
    uint64_t size;
    const uint8_t *p;
    uint32_t x, s;
    srm_error e = srm_rd_var64(r, &size);
    if (e) return e;
    if (size > srm_rd_left(r)) return SRM_E_TRUNCATED;
    if (size < 1) return SRM_E_CORRUPT;
    p = srm_rd_ptr(r);
    x = (uint32_t)(p[size - 1] >> 6);
    if (size < (uint64_t)x + 1) return SRM_E_CORRUPT;
    switch (x) {
    case 0: s = p[size - 1] & 0x3Fu; break;
    case 1: s = ((uint32_t)p[size - 2] | (uint32_t)p[size - 1] << 8) & 0x3FFFu; break;
    case 2:
        s = ((uint32_t)p[size - 3] | (uint32_t)p[size - 2] << 8 |
             (uint32_t)p[size - 1] << 16) & 0x3FFFFFu;
        break;
    default:
        s = ((uint32_t)p[size - 4] | (uint32_t)p[size - 3] << 8 |
             (uint32_t)p[size - 2] << 16 | (uint32_t)p[size - 1] << 24) & 0x3FFFFFFFu;
        break;
    }
    d->buf = p;
    d->offset = (size_t)size - (x + 1);
    d->state = s + d->l_base;
    if (d->state >= d->l_base * RANS_IO_BASE) return SRM_E_CORRUPT;
    return srm_rd_skip(r, (size_t)size);
}

static srm_error rans_read(rans_dec *d, uint32_t *out)
{
    uint32_t quo, rem, lo, hi, prob, b;
    while (d->state < d->l_base && d->offset > 0)
        d->state = d->state * RANS_IO_BASE + d->buf[--d->offset];
    /* An encoder's state never drops below l_base, so a decoder that runs
     * out of bytes before it gets back there is reading a corrupt stream. */
    if (d->state < d->l_base) return SRM_E_CORRUPT;
    quo = d->state >> d->bits;
    rem = d->state & ((1u << d->bits) - 1u);
    /* The entry holding rem lies between the entries holding the starts of
     * its bucket and of the next one. */
    b = rem >> d->bucket_shift;
    lo = d->bucket[b];
    hi = b + 1 < d->num_buckets ? d->bucket[b + 1] + 1 : d->n;
    while (hi - lo > 1) { /* last entry with cum <= rem */
        uint32_t mid = lo + (hi - lo) / 2;
        if (d->tab[mid].cum <= rem) lo = mid; else hi = mid;
    }
    prob = (lo + 1 < d->n ? d->tab[lo + 1].cum : (1u << d->bits)) - d->tab[lo].cum;
    d->state = quo * prob + rem - d->tab[lo].cum;
    *out = d->tab[lo].symbol;
    return SRM_OK;
}

static srm_error decode_raw(srm_rd *r, uint32_t num_values, uint32_t *out,
                            srm_arena *ws)
{
    uint8_t max_bit_length;
    uint32_t bits, i;
    rans_dec d;
    srm_error e = srm_rd_u8(r, &max_bit_length);
    if (e) return e;
    if (max_bit_length < 1 || max_bit_length > 18) return SRM_E_CORRUPT;
    bits = (3u * max_bit_length) / 2u;
    if (bits < 12) bits = 12;
    if (bits > 20) bits = 20;
    if ((e = read_table(r, bits, min_u32(num_values, 1u << bits), ws, &d)) != SRM_OK) return e;
    if ((e = start_rans(r, &d)) != SRM_OK) return e;
    for (i = 0; i < num_values; ++i)
        if ((e = rans_read(&d, &out[i])) != SRM_OK) return e;
    return SRM_OK;
}

/* n (<= 32) bits at bit position *pos of buf, least significant bit first. */
static srm_error read_bits(const uint8_t *buf, uint64_t nbits_total,
                           uint64_t *pos, uint32_t n, uint32_t *v)
{
    uint32_t x = 0, got = 0;
    uint64_t p = *pos;
    if (nbits_total - p < n) return SRM_E_TRUNCATED;
    while (got < n) {
        uint32_t shift = (uint32_t)(p & 7u);
        uint32_t take = 8u - shift;
        uint32_t byte = buf[p >> 3] >> shift;
        if (take > n - got) take = n - got;
        x |= (byte & ((1u << take) - 1u)) << got;
        got += take;
        p += take;
    }
    *pos = p;
    *v = x;
    return SRM_OK;
}

static srm_error decode_tagged(srm_rd *r, uint32_t num_values,
                               uint32_t num_components, uint32_t *out,
                               srm_arena *ws)
{
    rans_dec d;
    uint32_t i, j, groups = num_values / num_components;
    uint64_t pos = 0, nbits;
    size_t left;
    srm_error e;
    e = read_table(r, TAG_PRECISION_BITS, min_u32(groups, 1u << TAG_PRECISION_BITS), ws, &d);
    if (e) return e;
    if ((e = start_rans(r, &d)) != SRM_OK) return e;
    /* The raw bits run from here to at most the end of the input. */
    left = srm_rd_left(r);
    nbits = (uint64_t)left * 8u;
    for (i = 0; i < num_values; i += num_components) {
        uint32_t tag;
        if ((e = rans_read(&d, &tag)) != SRM_OK) return e;
        if (tag > MAX_TAG_BITS) return SRM_E_CORRUPT;
        for (j = 0; j < num_components; ++j)
            if ((e = read_bits(srm_rd_ptr(r), nbits, &pos, tag, &out[i + j])) != SRM_OK)
                return e;
    }
    return srm_rd_skip(r, (size_t)((pos + 7u) / 8u));
}

srm_error srm_symbols_decode(srm_rd *r, uint32_t num_values,
                             uint32_t num_components, uint32_t *out,
                             srm_arena *ws, uint8_t *coding)
{
    uint8_t scheme;
    size_t mark = srm_arena_mark(ws);
    srm_error e;
    *coding = SRM_DRACO_CODING_NONE;
    if (num_values == 0) return SRM_OK;
    if (num_components == 0 || num_values % num_components != 0)
        return SRM_E_INVALID_ARGUMENT;
    if ((e = srm_rd_u8(r, &scheme)) != SRM_OK) return e;
    if (scheme == 0) {
        *coding = SRM_DRACO_CODING_TAGGED;
        e = decode_tagged(r, num_values, num_components, out, ws);
    } else if (scheme == 1) {
        *coding = SRM_DRACO_CODING_RAW;
        e = decode_raw(r, num_values, out, ws);
    } else {
        e = SRM_E_CORRUPT;
    }
    srm_arena_reset(ws, mark);
    return e;
}

size_t srm_symbols_workspace_size(uint32_t num_values)
{
    const uint32_t cap = min_u32(num_values, 1u << 20);
    return srm_ws_add(srm_ws_array(cap ? cap : 1, sizeof(rans_entry)),
                      srm_ws_array((size_t)1 << bucket_bits(20, cap), sizeof(uint32_t)));
}
