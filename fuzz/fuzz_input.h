/*
 * The input of both libFuzzer harnesses (fmi2_fuzzer.c, fmi3_fuzzer.c): a
 * reader of little-endian values that yields zeros past the end, so every
 * input is a valid program, and the special reals and value references the
 * harnesses feed the FMU.  The valid value references come from the C table
 * of variables (sleigh_variables.h), which a test holds against the XML.
 */
#ifndef FUZZ_INPUT_H
#define FUZZ_INPUT_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "sleigh_variables.h"

/* ------------------------------------------------------------- the input */

typedef struct {
    const uint8_t *data;
    size_t size, pos;
} Reader;

static uint8_t take_u8(Reader *r) { return r->pos < r->size ? r->data[r->pos++] : 0; }

static uint32_t take_u32(Reader *r)
{
    uint32_t v = 0;
    int i;
    for (i = 0; i < 4; ++i) v |= (uint32_t)take_u8(r) << (8 * i);
    return v;
}

static uint64_t take_u64(Reader *r)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < 8; ++i) v |= (uint64_t)take_u8(r) << (8 * i);
    return v;
}

static int take_bool(Reader *r) { return take_u8(r) & 1; }
static size_t take_count(Reader *r) { return take_u8(r) % 12; }

static double take_real(Reader *r)
{
    const uint8_t s = take_u8(r);
    switch (s % 16) {
    case 0: return 0.0;
    case 1: return -0.0;
    case 2: return NAN;
    case 3: return INFINITY;
    case 4: return -INFINITY;
    case 5: return DBL_MAX;
    case 6: return -DBL_MAX;
    case 7: return DBL_MIN;
    case 8: return 4.9406564584124654e-324; /* smallest denormal */
    case 9: return 1e300;
    case 10: return -1e300;
    case 11: return (double)((int)take_u8(r) - 128);
    case 12: {
        const uint64_t bits = take_u64(r);
        double d;
        memcpy(&d, &bits, sizeof d);
        return d;
    }
    case 13: return 1e-300;
    default: { /* ordinary values: -327.68 .. 327.67 */
        const uint32_t lo = take_u8(r), hi = take_u8(r);
        return (double)(int16_t)(uint16_t)(lo | (hi << 8)) / 100.0;
    }
    }
}

#define AS_VR(vr, name, kind, slot) vr,
static const uint32_t VALID_VRS[] = {SLEIGH_VARIABLES(AS_VR)};
#undef AS_VR
#define N_VALID (sizeof VALID_VRS / sizeof VALID_VRS[0])

static uint32_t take_vr(Reader *r)
{
    const uint8_t s = take_u8(r);
    if (s < 0xF0) return VALID_VRS[s % N_VALID];
    switch (s & 3) {
    case 0: return 17 + (s & 0x0C) / 4; /* the gap 17..19 */
    case 1: return 0xFFFFFFFFu;
    default: return take_u32(r);
    }
}

#endif
