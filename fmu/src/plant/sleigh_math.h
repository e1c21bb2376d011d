/*
 * sin, cos and pow that give the same bits on every IEEE-754 binary64
 * platform (C99, no FMA contraction): the C libraries' differ in the last
 * bit now and then (glibc against MinGW's), which made the win64 FMU drift
 * from the linux64 one by 1.5e-12 over the 50 s open loop.  Generic: no
 * sleigh, no FMI.
 *
 * sin, cos: about one unit in the last place for |x| < 2^22 (argument
 * reduction by pi/2 in three parts); beyond that the C library's (still
 * correct, no longer the same bits everywhere).  pow: for x > 0 and
 * |y log x| < 700, exp(y log x) to about 1e-15 relative, for the step-size
 * control of the integrator; elsewhere the C library's.
 */
#ifndef SLEIGH_MATH_H
#define SLEIGH_MATH_H

void sleigh_sincos(double x, double *s, double *c);
double sleigh_sin(double x);
double sleigh_cos(double x);
double sleigh_pow(double x, double y);

#endif
