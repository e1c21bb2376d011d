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

#include "fuzz_reader.h"

static size_t take_count(Reader *r) { return take_u8(r) % 12; }
static double take_real(Reader *r) { return take_real_with(r, -1e300); }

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
