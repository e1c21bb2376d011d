/*
 * The oldest glibc the Linux binaries load on: GLIBC_2.17 (manylinux2014,
 * RHEL/CentOS 7).  glibc 2.29 gave pow (with exp and log) a new symbol
 * version, the same computation without the SVID error wrapper; a binary
 * linked against a newer glibc asks for pow@GLIBC_2.29 and does not load on
 * an older one; so did log, and glibc 2.35 hypot.  Include this after <math.h>
 * in every file that calls pow, log or hypot:
 * it binds them to the version every glibc of the platform has (x86_64: 2.2.5,
 * aarch64: 2.17, its first): the same functions, bit for bit; the old version
 * only adds errno handling on overflow and domain errors.  Elsewhere
 * (mingw-w64, musl, macOS) it does nothing.
 */
#ifndef SLEIGH_GLIBC_H
#define SLEIGH_GLIBC_H

#if defined(__GLIBC__) && defined(__x86_64__)
__asm__(".symver pow,pow@GLIBC_2.2.5");
__asm__(".symver log,log@GLIBC_2.2.5");
__asm__(".symver hypot,hypot@GLIBC_2.2.5");
#elif defined(__GLIBC__) && defined(__aarch64__)
__asm__(".symver pow,pow@GLIBC_2.17");
__asm__(".symver log,log@GLIBC_2.17");
__asm__(".symver hypot,hypot@GLIBC_2.17");
#endif

#endif
