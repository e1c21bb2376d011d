/*
 * The FMU-state books of both libFuzzer harnesses: the handles a harness
 * holds, the slot of the instance that made each (an FMU state belongs to
 * its instance, which frees it with itself), and the bytes of the last
 * state serialised, from which deserialisation inputs are made.
 */
#ifndef FUZZ_STATES_H
#define FUZZ_STATES_H

#include <stdlib.h>
#include <string.h>

#include "fuzz_input.h"

#define N_STATES 4

typedef struct {
    void *state[N_STATES];
    int owner[N_STATES];
    unsigned char *serialized;
    size_t serialized_size;
} StateBook;

static void **book_choose(StateBook *b, Reader *r) { return &b->state[take_u8(r) % N_STATES]; }

/* The instance in slot is about to be freed, and its states with it. */
static void book_forget(StateBook *b, int slot)
{
    int k;
    for (k = 0; k < N_STATES; ++k)
        if (b->state[k] != NULL && b->owner[k] == slot) b->state[k] = NULL;
}

/* After a call with *s as its output: accepted, *s is slot's. */
static void book_own(StateBook *b, void **s, int slot, int accepted)
{
    if (accepted && s >= b->state && s < b->state + N_STATES && *s != NULL)
        b->owner[s - b->state] = slot;
}

static void book_keep_serialized(StateBook *b, unsigned char *bytes, size_t n)
{
    free(b->serialized);
    b->serialized = bytes;
    b->serialized_size = n;
}

/* Bytes to deserialise (malloc'ed, *n of them): the last serialised state
 * with up to three bytes changed and maybe resealed (the last 8 bytes are
 * FNV-1a of the rest), or arbitrary bytes from the input, about near_size
 * of them when how says so. */
static unsigned char *book_bytes(StateBook *b, Reader *r, uint8_t how, size_t near_size, size_t *n)
{
    unsigned char *bytes;
    size_t i;
    if ((how & 1) && b->serialized != NULL) {
        *n = b->serialized_size;
        bytes = (unsigned char *)malloc(*n);
        memcpy(bytes, b->serialized, *n);
        for (i = 0; i < (size_t)((how >> 1) & 3); ++i) {
            const uint32_t at = take_u32(r);
            bytes[at % *n] ^= take_u8(r);
        }
        if ((how & 0x20) && *n >= 8) {
            uint64_t fnv = 1469598103934665603ull;
            for (i = 0; i < *n - 8; ++i) fnv = (fnv ^ bytes[i]) * 1099511628211ull;
            for (i = 0; i < 8; ++i) bytes[*n - 8 + i] = (unsigned char)(fnv >> (8 * i));
        }
        return bytes;
    }
    *n = take_u8(r);
    if (how & 2) *n += near_size;
    bytes = (unsigned char *)malloc(*n == 0 ? 1 : *n);
    for (i = 0; i < *n; ++i) bytes[i] = take_u8(r);
    return bytes;
}

#endif
