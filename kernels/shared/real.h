/* The kernels' real type: float, or double when built with -DGL_DOUBLE. */
#ifndef GRIDLIGHT_REAL_H
#define GRIDLIGHT_REAL_H
#ifdef __OPENCL_VERSION__
#ifdef GL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
typedef double2 real2;
typedef double8 real8;
typedef long intr;   /* the integer type of real comparisons */
typedef long8 intr8;
#define convert_real8 convert_double8
#define convert_intr8 convert_long8
#define REAL_MAX DBL_MAX
#else
typedef float real;
typedef float2 real2;
typedef float8 real8;
typedef int intr;
typedef int8 intr8;
#define convert_real8 convert_float8
#define convert_intr8 convert_int8
#define REAL_MAX FLT_MAX
#endif
#pragma OPENCL FP_CONTRACT OFF
/* Small helpers must inline: PoCL leaves plain `inline` functions as calls,
   which cost time and stop loops from vectorizing. */
#define GL_INLINE inline __attribute__((always_inline))
#endif
#endif
