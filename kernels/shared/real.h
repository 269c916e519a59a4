/* The kernels' real type: float, or double when built with -DGL_DOUBLE. */
#ifndef GRIDLIGHT_REAL_H
#define GRIDLIGHT_REAL_H
#ifdef __OPENCL_VERSION__
#ifdef GL_DOUBLE
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real;
#define REAL_MAX DBL_MAX
#else
typedef float real;
#define REAL_MAX FLT_MAX
#endif
#pragma OPENCL FP_CONTRACT OFF
#endif
#endif
