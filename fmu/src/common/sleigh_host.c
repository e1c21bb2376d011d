/*
 * The generic host layer behind both FMI versions and both models; see
 * sleigh_host.h.  No FMI types, no model; one mutable global, the
 * registry of live instances (below).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sleigh_host.h"

/* An FMU state: the model's payload after a header.  The header words come
 * first so that a host passing the state itself where its address is
 * expected makes the FMU read two non-pointer words, never the registry
 * link. */
struct SleighSavedState {
    uint32_t magic;
    uint32_t interface;
    SleighSavedState *next;
    union {
        double d;
        uint64_t u;
        void *p;
        long double ld;
    } payload[1]; /* state_size bytes from here (the union: their alignment) */
};

#define PAYLOAD(s) ((void *)(s)->payload)
#define STATE_BYTES(model) \
    (offsetof(SleighSavedState, payload) + ((model)->state_size > 0 ? (model)->state_size : 1))

/* ---------------------------------------------------------------- phases */

const char *sleigh_phase_name(const SleighDialect *dialect, unsigned phase)
{
    switch (phase) {
    case PHASE_INSTANTIATED: return "instantiated";
    case PHASE_INITIALIZATION: return "initialization mode";
    case PHASE_STEP: return dialect->step_phase;
    case PHASE_STEP_FAILED: return dialect->step_failed_phase;
    case PHASE_EVENT: return "event mode";
    case PHASE_CONTINUOUS: return "continuous-time mode";
    case PHASE_TERMINATED: return "terminated";
    default: return "unknown";
    }
}

int sleigh_is_phase(uint32_t phase, unsigned allowed)
{
    return !(phase == 0 || (phase & (phase - 1)) != 0 || !(phase & allowed));
}

/* ------------------------------------------------------- log categories */

static const char *const LOG_CATEGORY_NAMES[N_LOG_CATEGORIES] = {
    "logStatusError", "logStatusDiscard", "logStatusWarning", "logCalls", "logStatistics"};

const char *sleigh_log_category_name(LogCategory category)
{
    return LOG_CATEGORY_NAMES[category];
}

void sleigh_log_defaults(int logging[N_LOG_CATEGORIES], unsigned on)
{
    int k;
    for (k = 0; k < N_LOG_CATEGORIES; ++k) logging[k] = (on & SLEIGH_LOG_BIT(k)) ? 1 : 0;
    logging[LOG_STATUS_ERROR] = 1;
    logging[LOG_STATUS_DISCARD] = 1;
}

int sleigh_log_enabled(const int logging[N_LOG_CATEGORIES], LogCategory category)
{
    return logging[category] || category == LOG_STATUS_ERROR || category == LOG_STATUS_DISCARD;
}

SleighLogResult sleigh_set_logging(int logging[N_LOG_CATEGORIES], unsigned known, int on, size_t n,
                                   const char *const categories[], size_t *bad)
{
    int enable[N_LOG_CATEGORIES];
    size_t i;
    int k;
    for (k = 0; k < N_LOG_CATEGORIES; ++k) enable[k] = logging[k];
    if (n == 0)
        for (k = 0; k < N_LOG_CATEGORIES; ++k)
            if (known & SLEIGH_LOG_BIT(k)) enable[k] = on ? 1 : 0;
    for (i = 0; i < n; ++i) {
        int found = 0;
        *bad = i;
        if (categories[i] == NULL) return SLEIGH_LOG_NULL_CATEGORY;
        for (k = 0; k < N_LOG_CATEGORIES; ++k)
            if ((known & SLEIGH_LOG_BIT(k)) && strcmp(categories[i], LOG_CATEGORY_NAMES[k]) == 0) {
                enable[k] = on ? 1 : 0;
                found = 1;
            }
        if (!found) return SLEIGH_LOG_UNKNOWN_CATEGORY;
    }
    for (k = 0; k < N_LOG_CATEGORIES; ++k) logging[k] = enable[k];
    return SLEIGH_LOG_OK;
}

/* ---------------------------------------------------------------- logging */

static void vlog(const SleighHost *h, SleighStatus status, LogCategory category,
                 const char *prefix, const char *format, va_list args)
{
    static const char ellipsis[] = " [...]";
    /* The instance name (FMI 3.0), cut at SLEIGH_NAME_ROOM, then the body
     * in SLEIGH_LOG_SIZE bytes: long bodies are cut alike in both versions. */
    char text[SLEIGH_NAME_ROOM + SLEIGH_LOG_SIZE];
    char *body = text;
    size_t room = SLEIGH_LOG_SIZE;
    int n = 0, m;
    if (h == NULL || h->logger == NULL || h->dialect == NULL) return;
    if (!sleigh_log_enabled(h->logging, category)) return;
    if (h->dialect->prefix_instance_name) {
        n = snprintf(text, SLEIGH_NAME_ROOM, "%s: ", h->instance_name);
        if (n < 0 || n >= SLEIGH_NAME_ROOM) n = snprintf(text, SLEIGH_NAME_ROOM, "%.*s...: ",
                                                         SLEIGH_NAME_ROOM - 8, h->instance_name);
        body = text + (n > 0 ? n : 0);
    }
    n = prefix != NULL ? snprintf(body, room, "%s: ", prefix) : 0;
    if (n < 0 || (size_t)n >= room) n = 0;
    m = vsnprintf(body + n, room - (size_t)n, format, args);
    if (m < 0 || (size_t)m >= room - (size_t)n) memcpy(body + room - sizeof ellipsis, ellipsis, sizeof ellipsis);
    h->dialect->emit(h, status, sleigh_log_category_name(category), text);
}

void sleigh_host_log(const SleighHost *h, SleighStatus status, LogCategory category,
                     const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(h, status, category, NULL, format, args);
    va_end(args);
}

SleighStatus sleigh_host_error(const SleighHost *h, const char *function, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vlog(h, SLEIGH_ERROR, LOG_STATUS_ERROR, function, format, args);
    va_end(args);
    return SLEIGH_ERROR;
}

const char *sleigh_interface_name(SleighInterface interface)
{
    return interface == SLEIGH_CS ? "co-simulation" : "model-exchange";
}

const char *sleigh_interfaces_name(unsigned interfaces)
{
    switch (interfaces) {
    case SLEIGH_INTERFACE_BIT(SLEIGH_ME): return "model exchange";
    case SLEIGH_INTERFACE_BIT(SLEIGH_CS): return "co-simulation";
    default: return "model exchange and co-simulation";
    }
}

static const char *phase_name(const SleighHost *h, unsigned phase)
{
    return sleigh_phase_name(&h->dialect->names, phase);
}

/* ------------------------------------------------------ live instances */

/*
 * Every instance this binary instantiated and has not freed: a set of
 * addresses (open addressing, linear probing, at most half full) shared by
 * all instances and threads.  A pointer is looked up, never dereferenced,
 * before anything reads the instance: a freed, foreign or wild pointer is
 * refused.  Made of GCC atomics (no thread library: the binaries need
 * nothing newer than their libc).  Instantiation and free change the set
 * under a spin lock, inside a sequence count made odd while they do; a
 * lookup takes no lock (an atomic read-modify-write per call costs as much
 * as the call): it reads the count, probes, and probes again if the count
 * moved meanwhile.  A table outgrown stays allocated (a late reader may
 * still probe it) until the last instance is freed, when every table is.
 */
typedef struct AddressTable {
    struct AddressTable *older; /* the tables outgrown before this one */
    size_t capacity;            /* a power of two */
    const void *slot[1];        /* capacity of them */
} AddressTable;

static struct {
    unsigned char lock;
    unsigned long sequence; /* odd while the set changes */
    AddressTable *table;    /* NULL while there is no instance */
    size_t count;
} live_instances;

static void registry_lock(void)
{
    while (__atomic_test_and_set(&live_instances.lock, __ATOMIC_ACQUIRE))
        while (__atomic_load_n(&live_instances.lock, __ATOMIC_RELAXED)) {
        }
    __atomic_store_n(&live_instances.sequence, live_instances.sequence + 1u, __ATOMIC_RELAXED);
    __atomic_thread_fence(__ATOMIC_RELEASE);
}

static void registry_unlock(void)
{
    __atomic_store_n(&live_instances.sequence, live_instances.sequence + 1u, __ATOMIC_RELEASE);
    __atomic_clear(&live_instances.lock, __ATOMIC_RELEASE);
}

static size_t address_hash(const void *p, size_t capacity)
{
    uint64_t x = (uint64_t)(uintptr_t)p;
    x ^= x >> 29;
    x *= 0x9E3779B97F4A7C15ull;
    return (size_t)(x >> 32) & (capacity - 1u);
}

static const void *slot_at(const AddressTable *t, size_t i)
{
    return __atomic_load_n(&t->slot[i], __ATOMIC_RELAXED);
}

static void set_slot(AddressTable *t, size_t i, const void *p)
{
    __atomic_store_n(&t->slot[i], p, __ATOMIC_RELAXED);
}

/* The slot holding p, or the empty slot where it would go (at most
 * capacity probes: a table read while it changes may have no empty slot). */
static size_t table_slot(const AddressTable *t, const void *p)
{
    size_t i = address_hash(p, t->capacity), n;
    for (n = 0; n < t->capacity; ++n, i = (i + 1u) & (t->capacity - 1u)) {
        const void *s = slot_at(t, i);
        if (s == NULL || s == p) break;
    }
    return i;
}

static int registry_contains(const void *p)
{
    for (;;) {
        const unsigned long before = __atomic_load_n(&live_instances.sequence, __ATOMIC_ACQUIRE);
        const AddressTable *t = __atomic_load_n(&live_instances.table, __ATOMIC_ACQUIRE);
        /* Mostly found at its home slot, at most half full. */
        const int found = t != NULL && (slot_at(t, address_hash(p, t->capacity)) == p ||
                                        slot_at(t, table_slot(t, p)) == p);
        __atomic_thread_fence(__ATOMIC_ACQUIRE);
        if (!(before & 1u) && __atomic_load_n(&live_instances.sequence, __ATOMIC_RELAXED) == before)
            return found;
    }
}

static AddressTable *new_table(size_t capacity)
{
    AddressTable *t = (AddressTable *)calloc(1, offsetof(AddressTable, slot) + capacity * sizeof(void *));
    if (t != NULL) t->capacity = capacity;
    return t;
}

/* 0, or -1 when out of memory (nothing changed). */
static int registry_add(const void *p)
{
    AddressTable *t;
    registry_lock();
    t = live_instances.table;
    if (t == NULL || 2u * (live_instances.count + 1u) > t->capacity) {
        AddressTable *bigger = new_table(t != NULL ? 2u * t->capacity : 16u);
        size_t k;
        if (bigger == NULL) {
            registry_unlock();
            return -1;
        }
        for (k = 0; t != NULL && k < t->capacity; ++k)
            if (t->slot[k] != NULL) set_slot(bigger, table_slot(bigger, t->slot[k]), t->slot[k]);
        bigger->older = t;
        __atomic_store_n(&live_instances.table, bigger, __ATOMIC_RELEASE);
        t = bigger;
    }
    set_slot(t, table_slot(t, p), p);
    live_instances.count++;
    registry_unlock();
    return 0;
}

/* 1 if p was live (it is no longer), else 0. */
static int registry_remove(const void *p)
{
    AddressTable *t;
    size_t i, j, mask;
    registry_lock();
    t = live_instances.table;
    if (t == NULL || t->slot[i = table_slot(t, p)] != p) {
        registry_unlock();
        return 0;
    }
    mask = t->capacity - 1u;
    /* Backward-shift deletion: every later entry of the run stays findable. */
    for (j = (i + 1u) & mask; t->slot[j] != NULL; j = (j + 1u) & mask) {
        const size_t home = address_hash(t->slot[j], t->capacity);
        if (((j - home) & mask) >= ((j - i) & mask)) {
            set_slot(t, i, t->slot[j]);
            i = j;
        }
    }
    set_slot(t, i, NULL);
    if (--live_instances.count == 0) {
        __atomic_store_n(&live_instances.table, NULL, __ATOMIC_RELEASE);
        while (t != NULL) {
            AddressTable *older = t->older;
            free(t);
            t = older;
        }
    }
    registry_unlock();
    return 1;
}

/* ---------------------------------------------------------- lifecycle */

/* A stand-in instance whose only use is the host's logger. */
static void make_probe(SleighHost *probe, const SleighHostDialect *dialect,
                       const SleighInstantiation *args)
{
    memset(probe, 0, sizeof *probe);
    probe->dialect = dialect;
    probe->logger = args->logger;
    probe->environment = args->environment;
    probe->instance_name = (char *)(args->instance_name != NULL ? args->instance_name : "?");
    sleigh_log_defaults(probe->logging, 0);
}

void sleigh_host_refuse_instantiation(const SleighHostDialect *dialect,
                                      const SleighInstantiation *args, const char *format, ...)
{
    SleighHost probe;
    va_list list;
    make_probe(&probe, dialect, args);
    va_start(list, format);
    vlog(&probe, SLEIGH_ERROR, LOG_STATUS_ERROR, args->function, format, list);
    va_end(list);
}

SleighHost *sleigh_host_instantiate(const SleighHostDialect *dialect,
                                    const SleighInstantiation *args)
{
    const SleighModel *model = dialect->model;
    SleighHost probe, *h;
    size_t name_length;
    make_probe(&probe, dialect, args);
    if (!(model->interfaces & SLEIGH_INTERFACE_BIT(args->interface))) {
        sleigh_host_error(&probe, args->function, "this FMU is %s only",
                          sleigh_interfaces_name(model->interfaces));
        return NULL;
    }
    if (args->instance_name == NULL || args->instance_name[0] == '\0') {
        sleigh_host_error(&probe, args->function, "instanceName is empty");
        return NULL;
    }
    if (args->token == NULL || strcmp(args->token, dialect->token) != 0) {
        sleigh_host_error(&probe, args->function, "%s \"%s\" does not match this FMU's %s",
                          dialect->names.token_name,
                          args->token != NULL ? args->token : "(null)", dialect->token);
        return NULL;
    }
    h = (SleighHost *)args->allocate(1, model->instance_size);
    if (h == NULL) {
        sleigh_host_error(&probe, args->function, "out of memory");
        return NULL;
    }
    memset(h, 0, model->instance_size);
    name_length = strlen(args->instance_name);
    h->instance_name = (char *)args->allocate(name_length + 1, 1);
    if (h->instance_name == NULL) {
        args->release(h);
        sleigh_host_error(&probe, args->function, "out of memory");
        return NULL;
    }
    memcpy(h->instance_name, args->instance_name, name_length + 1);
    h->dialect = dialect;
    h->interface = args->interface;
    h->logger = args->logger;
    h->environment = args->environment;
    h->allocate = args->allocate;
    h->release = args->release;
    sleigh_log_defaults(h->logging, args->logging_on ? model->logging_on : 0u);
    model->init(h);
    model->reset(h);
    if (registry_add(h) != 0) {
        if (model->release != NULL) model->release(h);
        h->release(h->instance_name);
        h->release(h);
        sleigh_host_error(&probe, args->function, "out of memory");
        return NULL;
    }
    return h;
}

/* Frees a state that is not (or no longer) in the registry. */
static void discard_state(SleighHost *h, SleighSavedState *s, int drop_payload)
{
    if (drop_payload && h->dialect->model->drop != NULL) h->dialect->model->drop(h, PAYLOAD(s));
    s->magic = 0;
    h->release(s);
}

void sleigh_host_free(SleighHost *h)
{
    SleighSavedState *s, *next;
    if (h == NULL || !registry_remove(h)) return; /* already freed, or never an instance */
    for (s = h->states; s != NULL; s = next) {
        next = s->next;
        discard_state(h, s, 1);
    }
    if (h->dialect->model->release != NULL) h->dialect->model->release(h);
    h->release(h->instance_name);
    h->release(h);
}

SleighHost *sleigh_host_enter(void *instance, const char *function, int interface,
                              unsigned allowed)
{
    SleighHost *h = (SleighHost *)instance;
    /* Unknown (freed, foreign, wild): nothing to log through. */
    if (h == NULL || !registry_contains(h)) return NULL;
    if (interface != SLEIGH_ANY_INTERFACE && (int)h->interface != interface) {
        sleigh_host_error(h, function, "only for %s",
                          interface == SLEIGH_CS ? "co-simulation" : "model exchange");
        return NULL;
    }
    if (!(*h->phase & allowed)) {
        sleigh_host_error(h, function, "not allowed in %s", phase_name(h, *h->phase));
        return NULL;
    }
    return h;
}

SleighStatus sleigh_host_set_debug_logging(SleighHost *h, const char *function, int on, size_t n,
                                           const char *const categories[])
{
    size_t bad = 0;
    if (n > 0 && categories == NULL) return sleigh_host_error(h, function, "categories is NULL");
    switch (sleigh_set_logging(h->logging, h->dialect->log_categories, on, n, categories, &bad)) {
    case SLEIGH_LOG_NULL_CATEGORY: return sleigh_host_error(h, function, "category %zu is NULL", bad);
    case SLEIGH_LOG_UNKNOWN_CATEGORY:
        return sleigh_host_error(h, function, "unknown log category \"%s\"", categories[bad]);
    default: return SLEIGH_OK;
    }
}

SleighStatus sleigh_host_reset(SleighHost *h)
{
    h->dialect->model->reset(h);
    return SLEIGH_OK;
}

SleighStatus sleigh_host_start(SleighHost *h, const char *function, int tolerance_defined,
                               double tolerance, double start_time, int stop_time_defined,
                               double stop_time)
{
    return h->dialect->model->start(h, function, tolerance_defined, tolerance, start_time,
                                    stop_time_defined, stop_time);
}

SleighStatus sleigh_host_exit_initialization(SleighHost *h, const char *function)
{
    return h->dialect->model->exit_initialization(h, function);
}

SleighStatus sleigh_host_terminate(SleighHost *h) { return h->dialect->model->terminate(h); }

SleighStatus sleigh_host_do_step(SleighHost *h, const char *function, double t, double step,
                                 double *last_successful_time)
{
    return h->dialect->model->do_step(h, function, t, step, last_successful_time);
}

SleighStatus sleigh_host_output_derivatives(SleighHost *h, const char *function,
                                            const unsigned vr[], size_t nvr,
                                            const int32_t order[], double value[])
{
    return h->dialect->model->output_derivatives(h, function, vr, nvr, order, value);
}

SleighStatus sleigh_host_enter_phase(SleighHost *h, unsigned phase)
{
    *h->phase = phase;
    return SLEIGH_OK;
}

SleighStatus sleigh_host_no_such_variables(SleighHost *h, const char *function, const char *type,
                                           const unsigned vr[], size_t nvr, const void *values,
                                           size_t n_values)
{
    if (nvr == 0 && n_values == 0) return SLEIGH_OK;
    if (vr == NULL || values == NULL || nvr == 0)
        return sleigh_host_error(h, function, "NULL array or %zu values for %zu value references",
                                 n_values, nvr);
    return sleigh_host_error(h, function, "no %s variable has value reference %u (this FMU has "
                             "only %s variables)", type, vr[0], h->dialect->names.variable_types);
}

SleighStatus sleigh_host_unsupported(SleighHost *h, const char *function, const char *why)
{
    return sleigh_host_error(h, function, "not supported: %s", why);
}

SleighStatus sleigh_host_check_outputs(SleighHost *h, const char *function, int outputs_given)
{
    if (!outputs_given) return sleigh_host_error(h, function, "NULL output argument");
    return SLEIGH_OK;
}

/* ---------------------------------------------------------------- FMU state */

uint64_t sleigh_checksum(const unsigned char *p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* The live state at address p, or NULL; p is compared, never dereferenced. */
static SleighSavedState *live_state(const SleighHost *h, const void *p)
{
    SleighSavedState *s;
    for (s = h->states; s != NULL; s = s->next)
        if ((const void *)s == p) return s;
    return NULL;
}

static SleighStatus not_live(const SleighHost *h, const char *function, const char *what)
{
    return sleigh_host_error(h, function, "%snot a state of this %s (foreign, already freed or "
                             "another instance's)", what, h->dialect->model->instance_noun);
}

/* A new state, zeroed, not yet in the registry; NULL after logging why. */
static SleighSavedState *new_state(SleighHost *h, const char *function)
{
    const size_t bytes = STATE_BYTES(h->dialect->model);
    SleighSavedState *s = (SleighSavedState *)h->allocate(1, bytes);
    if (s == NULL) {
        sleigh_host_error(h, function, "out of memory");
        return NULL;
    }
    memset(s, 0, bytes);
    s->magic = h->dialect->state_magic;
    s->interface = (uint32_t)h->interface;
    return s;
}

static void link_state(SleighHost *h, SleighSavedState *s)
{
    s->next = h->states;
    h->states = s;
}

SleighStatus sleigh_host_get_state(SleighHost *h, const char *function, void **state)
{
    SleighSavedState *s;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    if (*state != NULL) {
        s = live_state(h, *state);
        if (s == NULL) return not_live(h, function, "the given state is ");
    } else {
        s = new_state(h, function);
        if (s == NULL) return SLEIGH_ERROR;
    }
    if (h->dialect->model->save(h, PAYLOAD(s)) != 0) {
        if (*state == NULL) discard_state(h, s, 1);
        return sleigh_host_error(h, function, "out of memory");
    }
    if (*state == NULL) {
        link_state(h, s);
        *state = s;
    }
    return SLEIGH_OK;
}

SleighStatus sleigh_host_set_state(SleighHost *h, const char *function, const void *state)
{
    const SleighSavedState *s;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    s = live_state(h, state);
    if (s == NULL) return not_live(h, function, "");
    if (h->dialect->model->restore(h, PAYLOAD(s)) != 0)
        return sleigh_host_error(h, function, "out of memory");
    return SLEIGH_OK;
}

SleighStatus sleigh_host_free_state(SleighHost *h, const char *function, void **state)
{
    SleighSavedState **link;
    if (state == NULL) return sleigh_host_error(h, function, "FMUstate is NULL");
    if (*state == NULL) return SLEIGH_OK;
    for (link = &h->states; *link != NULL; link = &(*link)->next)
        if ((void *)*link == *state) {
            SleighSavedState *s = *link;
            *link = s->next;
            discard_state(h, s, 1);
            *state = NULL;
            return SLEIGH_OK;
        }
    return not_live(h, function, "");
}

SleighStatus sleigh_host_state_size(SleighHost *h, const char *function, const void *state,
                                    size_t *size)
{
    const SleighSavedState *s;
    if (state == NULL || size == NULL)
        return sleigh_host_error(h, function, "NULL FMUstate or size");
    s = live_state(h, state);
    if (s == NULL) return not_live(h, function, "");
    *size = h->dialect->model->serial_size(h, PAYLOAD(s));
    return SLEIGH_OK;
}

SleighStatus sleigh_host_serialize(SleighHost *h, const char *function, const void *state,
                                   unsigned char *out, size_t size)
{
    const SleighSavedState *s;
    if (state == NULL || out == NULL)
        return sleigh_host_error(h, function, "NULL FMUstate or buffer");
    s = live_state(h, state);
    if (s == NULL) return not_live(h, function, "");
    return h->dialect->model->encode(h, function, (SleighInterface)s->interface, PAYLOAD(s), out,
                                     size);
}

SleighStatus sleigh_host_deserialize(SleighHost *h, const char *function, const unsigned char *in,
                                     size_t size, void **state)
{
    const SleighModel *model = h->dialect->model;
    SleighSavedState *fresh, *s;
    if (in == NULL || state == NULL)
        return sleigh_host_error(h, function, "NULL buffer or FMUstate");
    fresh = new_state(h, function);
    if (fresh == NULL) return SLEIGH_ERROR;
    if (model->decode(h, function, in, size, PAYLOAD(fresh)) != SLEIGH_OK) {
        discard_state(h, fresh, 0);
        return SLEIGH_ERROR;
    }
    if (*state == NULL) {
        link_state(h, fresh);
        *state = fresh;
        return SLEIGH_OK;
    }
    /* Into the live state *state: its payload replaced by the new one. */
    s = live_state(h, *state);
    if (s == NULL) {
        discard_state(h, fresh, 1);
        return not_live(h, function, "the given state is ");
    }
    if (model->drop != NULL) model->drop(h, PAYLOAD(s));
    memcpy(PAYLOAD(s), PAYLOAD(fresh), model->state_size);
    s->interface = fresh->interface;
    discard_state(h, fresh, 0);
    return SLEIGH_OK;
}
