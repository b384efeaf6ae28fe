/* math.h for measuring the decoder's code size with a cross compiler that
 * has no C library installed (`make size`): the declarations the allocator
 * uses, nothing more. Not for building a program. */
#ifndef SRM_FREESTANDING_MATH_H
#define SRM_FREESTANDING_MATH_H
double sqrt(double x);
double pow(double x, double y);
double sin(double x);
double tan(double x);
double floor(double x);
#define isfinite(x) __builtin_isfinite(x)
#endif
