/*
 * The reader every libFuzzer harness decodes its input with (the plant's FMI 2.0 and 3.0
 * harnesses through fuzz_input.h, the controller's directly): little-endian values that are
 * zeros past the end, so every input is a valid program, and the special reals.
 */
#ifndef FUZZ_READER_H
#define FUZZ_READER_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* ------------------------------------------------------------- the input */

typedef struct {
    const uint8_t *data;
    size_t size, pos;
} Reader;

static inline uint8_t take_u8(Reader *r) { return r->pos < r->size ? r->data[r->pos++] : 0; }

static inline uint32_t take_u32(Reader *r)
{
    uint32_t v = 0;
    int i;
    for (i = 0; i < 4; ++i) v |= (uint32_t)take_u8(r) << (8 * i);
    return v;
}

static inline uint64_t take_u64(Reader *r)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < 8; ++i) v |= (uint64_t)take_u8(r) << (8 * i);
    return v;
}

static inline int take_bool(Reader *r) { return take_u8(r) & 1; }

/* A real: one of 16 classes (signed zeros, NaN, infinities, extremes, denormals, raw bits,
 * ordinary values); class 10 is the harness's own value ``case10``. */
static inline double take_real_with(Reader *r, double case10)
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
    case 10: return case10;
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

#endif
