/*
 * vectors_common.h - hashing decoded output the way spec/vectors/ records it.
 * Shared by the C tests, the C++ conformance test and the vector generator.
 */
#ifndef SRMESH_TESTS_VECTORS_COMMON_H
#define SRMESH_TESTS_VECTORS_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

/* CRC-32 of 32-bit words serialized little-endian (independent of the host). */
static inline uint32_t crc32_words(const void *words, size_t count)
{
    const uint8_t *p = (const uint8_t *)words;
    uint32_t crc = 0;
    size_t i;
    for (i = 0; i < count; ++i) {
        uint32_t w;
        uint8_t b[4];
        memcpy(&w, p + 4 * i, 4);
        b[0] = (uint8_t)w;
        b[1] = (uint8_t)(w >> 8);
        b[2] = (uint8_t)(w >> 16);
        b[3] = (uint8_t)(w >> 24);
        crc = srm_crc32(crc, b, 4);
    }
    return crc;
}

/* A whole file in a malloc'd block of exactly its size (NULL on failure). */
static inline uint8_t *read_all(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    uint8_t *p;
    long n;
    *size = 0;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
    p = (uint8_t *)malloc(n ? (size_t)n : 1);
    if (p && fread(p, 1, (size_t)n, f) != (size_t)n) {
        free(p);
        p = NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return p;
}

#endif
