/* string.h for measuring the decoder's code size with a cross compiler that
 * has no C library installed (`make size`): the declarations the decoder
 * uses, nothing more. Not for building a program. */
#ifndef SRM_FREESTANDING_STRING_H
#define SRM_FREESTANDING_STRING_H
#include <stddef.h>
void *memcpy(void *dst, const void *src, size_t n);
void *memmove(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);
int memcmp(const void *a, const void *b, size_t n);
#endif
