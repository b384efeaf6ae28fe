/*
 * unroll.h - loops of a few steps unrolled in a build for speed.
 *
 * SRM_UNROLL(n) before a loop of n steps (a vertex's three coordinates, say)
 * has gcc and clang (both read GCC unroll) write it out step by step, so
 * that its values stay in registers rather than in arrays on the stack; in
 * a build for size, and for other compilers, it is nothing.
 */
#ifndef SRM_UNROLL_H
#define SRM_UNROLL_H

#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define SRM_PRAGMA(x) _Pragma(#x)
#define SRM_UNROLL(n) SRM_PRAGMA(GCC unroll n)
#else
#define SRM_UNROLL(n)
#endif

#endif
