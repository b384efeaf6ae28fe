/*
 * draco_bits.h - the two bit-level coders of Draco's edgebreaker method:
 * plain bit strings (traversal symbols, split edges) and the binary rANS
 * coder with an 8-bit probability of zero (start faces, crease flags).
 * spec/base-mesh.md, section 9, gives both.
 */
#ifndef SRM_DRACO_BITS_H
#define SRM_DRACO_BITS_H

#include "reader.h"

/* Bits of buf[0 .. size), least significant bit of each byte first. */
typedef struct srm_bits {
    const uint8_t *buf;
    uint64_t num_bits;
    uint64_t pos;
} srm_bits;

void srm_bits_init(srm_bits *b, const uint8_t *buf, size_t size);

/* n (1..32) bits as an integer, first bit lowest; SRM_E_CORRUPT past the
 * end (the caller knows what lies there and what it means). */
srm_error srm_bits_read(srm_bits *b, uint32_t n, uint32_t *v);

/* Bytes touched so far: ceil(pos / 8). */
size_t srm_bits_bytes(const srm_bits *b);

/* Binary rANS: L = 4096, 8-bit probabilities, one byte per renormalisation. */
typedef struct srm_rabs {
    const uint8_t *buf;
    size_t offset;      /* bytes of buf not yet consumed (read backwards) */
    uint32_t state;
    uint32_t prob_zero; /* 0..255 */
} srm_rabs;

/* Reads prob_zero (UI8), a varUI32 byte count and that many bytes, and sets
 * up the decoder on them; the reader ends up after the bytes. */
srm_error srm_rabs_start(srm_rd *r, srm_rabs *d);

/* One bit. SRM_E_CORRUPT when the state runs dry: an encoder's state never
 * does before its last bit, so the stream holds fewer bits than asked for. */
srm_error srm_rabs_read(srm_rabs *d, uint32_t *bit);

#endif
