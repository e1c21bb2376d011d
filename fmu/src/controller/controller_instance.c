/* The sleigh controller as a model of the generic host layer (see controller_instance.h). */
#include "controller_instance.h"

#include <math.h>
#include <string.h>

#include "controller_variables.h"

#define CTRL(h) ((CtrlInstance *)(h))
#define STATE_VERSION 5u /* 2: the checksum at the end; 3: noise, speed loop, x and y; 4: waypoints;
                           * 5: the windows of x and y for every law */

/* ------------------------------------------------------------- the data */

static void clear_run(SleighHost *h)
{
    CtrlInstance *const c = CTRL(h);
    window_free(&c->d.window, h->release);
    waypoint_state_free(&c->d.waypoints, h->release);
    c->d.time = 0.0;
    c->d.stop_time = -1.0;
    c->d.theta = 0.0;
    c->d.omega = 0.0;
    c->d.x = 0.0;
    c->d.y = 0.0;
    c->d.u = 0.0;
    speed_loop_init(&c->d.speed);
    c->outputs_valid = 0;
}

static void ctrl_init(SleighHost *h)
{
    CtrlInstance *const c = CTRL(h);
    h->phase = &c->d.phase;
    window_init(&c->d.window);
    waypoint_state_init(&c->d.waypoints);
}

static void ctrl_reset(SleighHost *h)
{
    CtrlInstance *const c = CTRL(h);
    clear_run(h);
    controller_default_parameters(&c->d.params);
    c->d.phase = PHASE_INSTANTIATED;
}

static void ctrl_release(SleighHost *h)
{
    window_free(&CTRL(h)->d.window, h->release);
    waypoint_state_free(&CTRL(h)->d.waypoints, h->release);
}

/* A copy of src with exact-size arrays of its own in *out (an empty window without arrays
 * stays without): 0, or -1 if out of memory (nothing allocated). */
static int duplicate_window(Window *out, const Window *src, ControllerAllocate allocate,
                            ControllerRelease release)
{
    uint64_t k;
    Window fresh = *src; /* counters and sums; arrays of its own, room for base .. n */
    fresh.capacity = 0;
    fresh.t = fresh.v = fresh.s = fresh.w = NULL;
    if (src->capacity == 0) {
        *out = fresh;
        return 0;
    }
    if (window_reserve(&fresh, allocate, release) != 0) return -1;
    for (k = src->base; k < src->n; ++k) {
        uint64_t from = k & (src->capacity - 1u), to = k & (fresh.capacity - 1u);
        fresh.t[to] = src->t[from];
        fresh.v[to] = src->v[from];
        fresh.s[to] = src->s[from];
        fresh.w[to] = src->w[from];
    }
    *out = fresh;
    return 0;
}

/* A copy of from's data into to, the windows' arrays of its own; on failure to is as it was. */
static int copy_data(CtrlData *to, const CtrlData *from, ControllerAllocate allocate,
                     ControllerRelease release)
{
    Window window, wx, wy;
    if (duplicate_window(&window, &from->window, allocate, release) != 0) return -1;
    if (duplicate_window(&wx, &from->waypoints.x, allocate, release) != 0) {
        window_free(&window, release);
        return -1;
    }
    if (duplicate_window(&wy, &from->waypoints.y, allocate, release) != 0) {
        window_free(&window, release);
        window_free(&wx, release);
        return -1;
    }
    window_free(&to->window, release);
    waypoint_state_free(&to->waypoints, release);
    *to = *from;
    to->window = window;
    to->waypoints.x = wx;
    to->waypoints.y = wy;
    return 0;
}

/* ------------------------------------------------------------ FMU state */

static int ctrl_save(SleighHost *h, void *payload)
{
    return copy_data((CtrlData *)payload, &CTRL(h)->d, h->allocate, h->release);
}

static int ctrl_restore(SleighHost *h, const void *payload)
{
    if (copy_data(&CTRL(h)->d, (const CtrlData *)payload, h->allocate, h->release) != 0) return -1;
    CTRL(h)->outputs_valid = 0;
    return 0;
}

static void ctrl_drop(SleighHost *h, void *payload)
{
    window_free(&((CtrlData *)payload)->window, h->release);
    waypoint_state_free(&((CtrlData *)payload)->waypoints, h->release);
}

/* The serialised layout: 3 + N_INTEGER_PARAMETERS words (magic, version,
 * phase, the integer parameters: law), 4 + N_REAL_PARAMETERS doubles (time,
 * stop_time, theta, omega, the 12 real parameters), the parameters in the
 * order of the table (controller_parameters.h), 4 counters
 * (base, n, first, since_anchor), 4 doubles (t0, v0, sum, compensation),
 * 8 doubles (the inputs x, y; the speed loop: started 0 or 1, amplitude, next
 * boundary, t0, x0, y0), 2 words (waypoints reached, has_reference) and 2 + 8 doubles (the
 * input u, the last bearing; t0, v0, sum, compensation of the windows of x, then y), the array
 * parameters (each whole, in the table's order), then per stored sample t, v, s, w and
 * v, s, w of x and of y (their windows share theta's times and counters; every law has them),
 * host byte order; last, the checksum
 * of everything before it (sleigh_checksum, 8 bytes little-endian, as the
 * plant's).  The phase as versions 1 and 2 number it: 1 instantiated, 2
 * initialization, 4 step, 8 terminated. */
#define N_REAL_PARAMETERS CONTROLLER_N_PARAMETERS_REAL
#define N_INTEGER_PARAMETERS CONTROLLER_N_PARAMETERS_INTEGER
#define N_WORDS (3 + N_INTEGER_PARAMETERS)
#define N_SPEED 8
#define N_WAYPOINT_WORDS 2
#define N_WAYPOINT_REALS 10
#define ARRAY_SIZE(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                   description)                                                            \
    +(size)
#define N_ARRAY_VALUES (0 CONTROLLER_ARRAYS(ARRAY_SIZE, ~))
#define HEADER_SIZE                                                                      \
    (N_WORDS * 4 + (4 + N_REAL_PARAMETERS) * 8 + 4 * 8 + 4 * 8 + N_SPEED * 8 +            \
     N_WAYPOINT_WORDS * 4 + N_WAYPOINT_REALS * 8 + N_ARRAY_VALUES * 8)

/* The array parameters' values in the serialised order, to or from out. */
static void arrays_out(const ControllerParameters *p, double *out)
{
#define ARRAY_OUT(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                  description)                                                            \
    memcpy(out, p->field, sizeof p->field);                                               \
    out += (size);
    CONTROLLER_ARRAYS(ARRAY_OUT, ~)
#undef ARRAY_OUT
}

static void arrays_in(ControllerParameters *p, const double *in)
{
#define ARRAY_IN(arg, enum_, vr, first, size, count, name, field, start, type, unit, rule, \
                 description)                                                            \
    memcpy(p->field, in, sizeof p->field);                                               \
    in += (size);
    CONTROLLER_ARRAYS(ARRAY_IN, ~)
#undef ARRAY_IN
}
/* The bytes of one stored sample: t, v, s, w of theta, and v, s, w of x and y. */
#define SAMPLE_SIZE (10 * 8)
#define CHECKSUM_SIZE 8
#define TERMINATED_CODE 8u

/* The parameter of value reference vr of each kind, or NULL (from the table). */
static double *real_parameter(ControllerParameters *p, unsigned vr)
{
#define ADDRESS_REAL_REAL(enum_, field) case enum_: return &p->field;
#define ADDRESS_REAL_INTEGER(enum_, field)
#define REAL_CASE(arg, enum_, vr, name, field, kind, start, type, unit, min, max, rule,   \
                  description)                                                           \
    ADDRESS_REAL_##kind(enum_, field)
    switch (vr) {
    CONTROLLER_PARAMETERS(REAL_CASE, ~)
    default: break;
    }
#undef REAL_CASE
    /* An element of an array (FMI 2.0's name[i], i = 1 .. size). */
#define ELEMENT(arg, enum_, vr_, first, size, count, name, field, start, type, unit, rule,  \
                description)                                                             \
    if (vr >= (unsigned)(first) && vr < (unsigned)(first) + (unsigned)(size))              \
        return &p->field[vr - (unsigned)(first)];
    CONTROLLER_ARRAYS(ELEMENT, ~)
#undef ELEMENT
    return NULL;
}

static int *integer_parameter(ControllerParameters *p, unsigned vr)
{
#define ADDRESS_INTEGER_REAL(enum_, field)
#define ADDRESS_INTEGER_INTEGER(enum_, field) case enum_: return &p->field;
#define INTEGER_CASE(arg, enum_, vr, name, field, kind, start, type, unit, min, max, rule, \
                     description)                                                         \
    ADDRESS_INTEGER_##kind(enum_, field)
    switch (vr) {
    CONTROLLER_PARAMETERS(INTEGER_CASE, ~)
    default: return NULL;
    }
#undef INTEGER_CASE
}

/* The table's name of the scalar parameter of value reference vr, or NULL. */
static const char *parameter_name(unsigned vr)
{
#define NAME_CASE(arg, enum_, vr_, name, field, kind, start, type, unit, min, max, rule, \
                  description)                                                          \
    case enum_: return name;
    switch (vr) {
    CONTROLLER_PARAMETERS(NAME_CASE, ~)
    default: return NULL;
    }
#undef NAME_CASE
}

/* The value references of each kind in the table's (the serialised) order. */
#define VR_OF_REAL_REAL(enum_) enum_,
#define VR_OF_REAL_INTEGER(enum_)
#define VR_OF_INTEGER_REAL(enum_)
#define VR_OF_INTEGER_INTEGER(enum_) enum_,
#define VR_OF(want, enum_, vr, name, field, kind, start, type, unit, min, max, rule, description) \
    VR_OF_##want##_##kind(enum_)
static const unsigned REAL_PARAMETER_VRS[N_REAL_PARAMETERS] = {CONTROLLER_PARAMETERS(VR_OF, REAL)};
static const unsigned INTEGER_PARAMETER_VRS[N_INTEGER_PARAMETERS] = {
    CONTROLLER_PARAMETERS(VR_OF, INTEGER)};
#undef VR_OF

static uint32_t phase_code(unsigned phase)
{
    return phase == PHASE_TERMINATED ? TERMINATED_CODE : (uint32_t)phase;
}

/* The phase of a serialised code, or 0. */
static unsigned phase_of_code(uint32_t code)
{
    switch (code) {
    case PHASE_INSTANTIATED: case PHASE_INITIALIZATION: case PHASE_STEP: return (unsigned)code;
    case TERMINATED_CODE: return PHASE_TERMINATED;
    default: return 0;
    }
}

static size_t ctrl_serial_size(const SleighHost *h, const void *payload)
{
    const CtrlData *s = (const CtrlData *)payload;
    (void)h;
    return HEADER_SIZE + (size_t)(s->window.n - s->window.base) * SAMPLE_SIZE +
           CHECKSUM_SIZE;
}

static unsigned char *put(unsigned char *p, const void *x, size_t n)
{
    memcpy(p, x, n);
    return p + n;
}

static void put_checksum(unsigned char *p, uint64_t checksum)
{
    int i;
    for (i = 0; i < CHECKSUM_SIZE; ++i) p[i] = (unsigned char)(checksum >> (8 * i));
}

static uint64_t stored_checksum(const unsigned char *p)
{
    uint64_t checksum = 0;
    int i;
    for (i = 0; i < CHECKSUM_SIZE; ++i) checksum |= (uint64_t)p[i] << (8 * i);
    return checksum;
}

static const unsigned char *take(const unsigned char *p, void *x, size_t n)
{
    memcpy(x, p, n);
    return p + n;
}

static SleighStatus ctrl_encode(SleighHost *h, const char *function, SleighInterface interface,
                                const void *payload, unsigned char *out, size_t size)
{
    const CtrlData *s = (const CtrlData *)payload;
    const size_t needed = ctrl_serial_size(h, payload);
    unsigned char *const start = out;
    uint32_t words[N_WORDS], waypoint_words[N_WAYPOINT_WORDS];
    uint64_t counters[4], k;
    double reals[4 + N_REAL_PARAMETERS], sums[4], speed[N_SPEED], arrays[N_ARRAY_VALUES];
    double waypoint_reals[N_WAYPOINT_REALS];
    const Window *wx = &s->waypoints.x, *wy = &s->waypoints.y;
    ControllerParameters params;
    int i;
    (void)interface;
    if (size != needed)
        return sleigh_host_error(h, function, "size %zu is not the state's serialized size %zu",
                                 size, needed);
    params = s->params;
    words[0] = h->dialect->state_magic;
    words[1] = STATE_VERSION;
    words[2] = phase_code(s->phase);
    for (i = 0; i < N_INTEGER_PARAMETERS; ++i)
        words[3 + i] = (uint32_t)(int32_t)*integer_parameter(&params, INTEGER_PARAMETER_VRS[i]);
    reals[0] = s->time;
    reals[1] = s->stop_time;
    reals[2] = s->theta;
    reals[3] = s->omega;
    for (i = 0; i < N_REAL_PARAMETERS; ++i) reals[4 + i] = *real_parameter(&params, REAL_PARAMETER_VRS[i]);
    counters[0] = s->window.base;
    counters[1] = s->window.n;
    counters[2] = s->window.cursor.first;
    counters[3] = s->window.cursor.since_anchor;
    sums[0] = s->window.t0;
    sums[1] = s->window.v0;
    sums[2] = s->window.cursor.sum;
    sums[3] = s->window.cursor.compensation;
    speed[0] = s->x;
    speed[1] = s->y;
    speed[2] = s->speed.started ? 1.0 : 0.0;
    speed[3] = s->speed.amplitude;
    speed[4] = s->speed.next_boundary;
    speed[5] = s->speed.t0;
    speed[6] = s->speed.x0;
    speed[7] = s->speed.y0;
    out = put(out, words, sizeof words);
    out = put(out, reals, sizeof reals);
    out = put(out, counters, sizeof counters);
    out = put(out, sums, sizeof sums);
    out = put(out, speed, sizeof speed);
    waypoint_words[0] = (uint32_t)(int32_t)s->waypoints.reached;
    waypoint_words[1] = s->waypoints.has_reference ? 1u : 0u;
    waypoint_reals[0] = s->u;
    waypoint_reals[1] = s->waypoints.reference;
    waypoint_reals[2] = wx->t0;
    waypoint_reals[3] = wx->v0;
    waypoint_reals[4] = wx->cursor.sum;
    waypoint_reals[5] = wx->cursor.compensation;
    waypoint_reals[6] = wy->t0;
    waypoint_reals[7] = wy->v0;
    waypoint_reals[8] = wy->cursor.sum;
    waypoint_reals[9] = wy->cursor.compensation;
    out = put(out, waypoint_words, sizeof waypoint_words);
    out = put(out, waypoint_reals, sizeof waypoint_reals);
    arrays_out(&params, arrays);
    out = put(out, arrays, sizeof arrays);
    for (k = s->window.base; k < s->window.n; ++k) {
        uint64_t j = k & (s->window.capacity - 1u);
        double sample[10];
        sample[0] = s->window.t[j];
        sample[1] = s->window.v[j];
        sample[2] = s->window.s[j];
        sample[3] = s->window.w[j];
        {
            uint64_t jx = k & (wx->capacity - 1u), jy = k & (wy->capacity - 1u);
            sample[4] = wx->v[jx];
            sample[5] = wx->s[jx];
            sample[6] = wx->w[jx];
            sample[7] = wy->v[jy];
            sample[8] = wy->s[jy];
            sample[9] = wy->w[jy];
        }
        out = put(out, sample, SAMPLE_SIZE);
    }
    put_checksum(out, sleigh_checksum(start, needed - CHECKSUM_SIZE));
    return SLEIGH_OK;
}

static SleighStatus ctrl_decode(SleighHost *h, const char *function, const unsigned char *in,
                                size_t size, void *payload)
{
    CtrlData *s = (CtrlData *)payload;
    uint32_t words[N_WORDS], waypoint_words[N_WAYPOINT_WORDS];
    uint64_t counters[4], stored, k;
    double reals[4 + N_REAL_PARAMETERS], sums[4], speed[N_SPEED], arrays[N_ARRAY_VALUES];
    double waypoint_reals[N_WAYPOINT_REALS];
    double previous = -HUGE_VAL;
    const unsigned char *p = in, *samples;
    const char *problem;
    ControllerParameters params;
    const size_t sample_size = SAMPLE_SIZE;
    int i;
    if (size < HEADER_SIZE + CHECKSUM_SIZE)
        return sleigh_host_error(h, function, "%zu bytes are too few for a state (at least %d)",
                                 size, HEADER_SIZE + CHECKSUM_SIZE);
    p = take(p, words, sizeof words);
    p = take(p, reals, sizeof reals);
    p = take(p, counters, sizeof counters);
    p = take(p, sums, sizeof sums);
    p = take(p, speed, sizeof speed);
    p = take(p, waypoint_words, sizeof waypoint_words);
    p = take(p, waypoint_reals, sizeof waypoint_reals);
    p = take(p, arrays, sizeof arrays);
    samples = p;
    if (words[0] != h->dialect->state_magic)
        return sleigh_host_error(h, function, "not a serialized state of this FMU (magic)");
    if (words[1] != STATE_VERSION)
        return sleigh_host_error(h, function, "format version %u, this FMU reads %u",
                                 (unsigned)words[1], STATE_VERSION);
    size -= CHECKSUM_SIZE;
    if (stored_checksum(in + size) != sleigh_checksum(in, size))
        return sleigh_host_error(h, function, "checksum mismatch (corrupted state)");
    if (phase_of_code(words[2]) == 0)
        return sleigh_host_error(h, function, "bad phase %u in the serialized state",
                                 (unsigned)words[2]);
    for (i = 0; i < N_INTEGER_PARAMETERS; ++i)
        *integer_parameter(&params, INTEGER_PARAMETER_VRS[i]) = (int)(int32_t)words[3 + i];
    for (i = 0; i < N_REAL_PARAMETERS; ++i) *real_parameter(&params, REAL_PARAMETER_VRS[i]) = reals[4 + i];
    arrays_in(&params, arrays);
    problem = controller_check_parameters(&params);
    if (problem != NULL) return sleigh_host_error(h, function, "serialized state: %s", problem);
    {
        const int32_t reached = (int32_t)waypoint_words[0];
        if (reached < 0 || reached > params.waypoint_count)
            return sleigh_host_error(h, function, "serialized state: %d waypoints reached of "
                                     "waypoint_count = %d", (int)reached, params.waypoint_count);
        if (waypoint_words[1] > 1u)
            return sleigh_host_error(h, function, "serialized state: the waypoints' has_reference "
                                     "flag is %u, not 0 or 1", (unsigned)waypoint_words[1]);
        for (i = 0; i < N_WAYPOINT_REALS; ++i)
            if (!isfinite(waypoint_reals[i]))
                return sleigh_host_error(h, function, "serialized state: a non-finite input u or "
                                         "waypoint value");
    }
    for (i = 0; i < 4; ++i)
        if (!isfinite(reals[i]) || !isfinite(sums[i]))
            return sleigh_host_error(h, function, "serialized state: a non-finite time, input or sum");
    for (i = 0; i < N_SPEED; ++i)
        if (i == 4 ? isnan(speed[i]) || !(speed[i] > 0.0) : !isfinite(speed[i]))
            return sleigh_host_error(h, function, "serialized state: a non-finite input x, y or "
                                     "speed-loop value");
    if (speed[2] != 0.0 && speed[2] != 1.0)
        return sleigh_host_error(h, function, "serialized state: the speed loop's started flag "
                                 "is %g, not 0 or 1", speed[2]);
    if (counters[1] < counters[0] || counters[2] > counters[1] ||
        counters[0] != (counters[2] > 0 ? counters[2] - 1 : 0))
        return sleigh_host_error(h, function, "serialized state: inconsistent sample counters");
    stored = counters[1] - counters[0];
    if (stored > (size - HEADER_SIZE) / sample_size || size != HEADER_SIZE + stored * sample_size)
        return sleigh_host_error(h, function, "%zu bytes do not hold the %llu samples the state names",
                                 size, (unsigned long long)stored);
    for (k = 0; k < stored; ++k) {
        double sample[10];
        int finite = 1, j;
        take(samples + k * sample_size, sample, sample_size);
        for (j = 0; j < (int)(sample_size / 8); ++j) finite = finite && isfinite(sample[j]);
        if (!finite || !(sample[0] > previous))
            return sleigh_host_error(h, function, "serialized state: sample %llu is not finite or not later",
                                     (unsigned long long)(counters[0] + k));
        previous = sample[0];
    }
    if (stored > 0 && !(reals[0] > previous))
        return sleigh_host_error(h, function, "serialized state: the time is not after the last sample");
    window_init(&s->window);
    waypoint_state_init(&s->waypoints);
    s->window.base = counters[0];
    s->window.n = counters[1];
    s->window.cursor.first = counters[2];
    s->window.cursor.since_anchor = counters[3];
    /* The windows of x and y: theta's times and counters (they are committed together). */
    s->waypoints.x = s->window;
    s->waypoints.y = s->window;
    if (window_reserve(&s->window, h->allocate, h->release) != 0 ||
        window_reserve(&s->waypoints.x, h->allocate, h->release) != 0 ||
        window_reserve(&s->waypoints.y, h->allocate, h->release) != 0) {
        window_free(&s->window, h->release);
        waypoint_state_free(&s->waypoints, h->release);
        return sleigh_host_error(h, function, "out of memory");
    }
    for (k = 0; k < stored; ++k) {
        double sample[10];
        uint64_t j = (counters[0] + k) & (s->window.capacity - 1u);
        take(samples + k * sample_size, sample, sample_size);
        s->window.t[j] = sample[0];
        s->window.v[j] = sample[1];
        s->window.s[j] = sample[2];
        s->window.w[j] = sample[3];
        {
            Window *wx = &s->waypoints.x, *wy = &s->waypoints.y;
            uint64_t jx = (counters[0] + k) & (wx->capacity - 1u), jy = (counters[0] + k) & (wy->capacity - 1u);
            wx->t[jx] = sample[0];
            wx->v[jx] = sample[4];
            wx->s[jx] = sample[5];
            wx->w[jx] = sample[6];
            wy->t[jy] = sample[0];
            wy->v[jy] = sample[7];
            wy->s[jy] = sample[8];
            wy->w[jy] = sample[9];
        }
    }
    s->window.t0 = sums[0];
    s->window.v0 = sums[1];
    s->window.cursor.sum = sums[2];
    s->window.cursor.compensation = sums[3];
    {
        s->waypoints.x.t0 = waypoint_reals[2];
        s->waypoints.x.v0 = waypoint_reals[3];
        s->waypoints.x.cursor.sum = waypoint_reals[4];
        s->waypoints.x.cursor.compensation = waypoint_reals[5];
        s->waypoints.y.t0 = waypoint_reals[6];
        s->waypoints.y.v0 = waypoint_reals[7];
        s->waypoints.y.cursor.sum = waypoint_reals[8];
        s->waypoints.y.cursor.compensation = waypoint_reals[9];
    }
    s->waypoints.reached = (int)(int32_t)waypoint_words[0];
    s->waypoints.has_reference = waypoint_words[1] == 1u;
    s->waypoints.reference = waypoint_reals[1];
    s->u = waypoint_reals[0];
    s->phase = phase_of_code(words[2]);
    s->time = reals[0];
    s->stop_time = reals[1];
    s->theta = reals[2];
    s->omega = reals[3];
    s->x = speed[0];
    s->y = speed[1];
    s->speed.started = speed[2] == 1.0;
    s->speed.amplitude = speed[3];
    s->speed.next_boundary = speed[4];
    s->speed.t0 = speed[5];
    s->speed.x0 = speed[6];
    s->speed.y0 = speed[7];
    for (i = 0; i < N_INTEGER_PARAMETERS; ++i)
        *integer_parameter(&s->params, INTEGER_PARAMETER_VRS[i]) = (int)(int32_t)words[3 + i];
    for (i = 0; i < N_REAL_PARAMETERS; ++i) *real_parameter(&s->params, REAL_PARAMETER_VRS[i]) = reals[4 + i];
    arrays_in(&s->params, arrays);
    return SLEIGH_OK;
}


/* ---------------------------------------------------------- lifecycle */

SleighStatus ctrl_setup(SleighHost *h, const char *function, int tolerance_defined,
                        double tolerance, double start_time, int stop_time_defined,
                        double stop_time)
{
    CtrlInstance *const c = CTRL(h);
    (void)tolerance_defined; /* the controller integrates nothing */
    (void)tolerance;
    if (!isfinite(start_time))
        return sleigh_host_error(h, function, "startTime must be finite, got %g", start_time);
    if (stop_time_defined && !(isfinite(stop_time) && stop_time > start_time))
        return sleigh_host_error(h, function, "stopTime (%g) must be finite and after startTime (%g)",
                                 stop_time, start_time);
    c->d.time = start_time;
    c->d.stop_time = stop_time_defined ? stop_time : -1.0;
    c->outputs_valid = 0;
    return SLEIGH_OK;
}

SleighStatus ctrl_exit_initialization(SleighHost *h, const char *function)
{
    CtrlInstance *const c = CTRL(h);
    const char *problem = controller_check_parameters(&c->d.params);
    if (problem != NULL) return sleigh_host_error(h, function, "%s", problem);
    c->d.phase = PHASE_STEP;
    return SLEIGH_OK;
}

SleighStatus ctrl_terminate(SleighHost *h)
{
    CTRL(h)->d.phase = PHASE_TERMINATED;
    return SLEIGH_OK;
}

/* ------------------------------------------------------------ get and set */

static SleighStatus update_outputs(CtrlInstance *c, const char *function)
{
    if (c->outputs_valid) return SLEIGH_OK;
    if (window_reserve(&c->d.window, c->host.allocate, c->host.release) != 0 ||
        waypoint_state_reserve(&c->d.waypoints, &c->d.params, c->host.allocate, c->host.release) != 0)
        return sleigh_host_error(&c->host, function, "out of memory (sample window of %llu samples)",
                                 (unsigned long long)window_stored(&c->d.window));
    controller_evaluate(&c->d.window, &c->d.speed, &c->d.waypoints, &c->d.params, c->d.time,
                        c->d.theta, c->d.omega, c->d.x, c->d.y, c->d.u, c->d.stop_time, &c->outputs);
    c->outputs_valid = 1;
    return SLEIGH_OK;
}

/* The name of the first non-finite output of o (with the derivatives if
 * derivatives), or NULL. */
static const char *non_finite_output(const ControllerOutputs *o, int derivatives)
{
    if (!isfinite(o->tau)) return "tau";
    if (!isfinite(o->theta_mean)) return "theta_mean";
    if (!isfinite(o->heading_torque)) return "heading_torque";
    if (!isfinite(o->theta_reference)) return "theta_reference";
    if (!isfinite(o->feedforward_torque)) return "feedforward_torque";
    if (!isfinite(o->noise_torque)) return "noise_torque";
    if (!isfinite(o->amplitude)) return "amplitude";
    if (!isfinite(o->x_mean)) return "x_mean";
    if (!isfinite(o->y_mean)) return "y_mean";
    if (derivatives && !isfinite(o->tau_rate)) return "the first derivative of tau";
    if (derivatives && !isfinite(o->tau_accel)) return "the second derivative of tau";
    return NULL;
}

/* Logs why the outputs are not returned (or the step not taken): one
 * message; returns SLEIGH_DISCARD.  The instance is left as it was. */
static SleighStatus discard_non_finite(CtrlInstance *c, const char *function, const char *output)
{
    const CtrlData *d = &c->d;
    sleigh_host_log(&c->host, SLEIGH_DISCARD, LOG_STATUS_DISCARD,
                    "%s: %s would not be finite at t = %.17g (theta = %.17g, omega = %.17g, ki = %g, "
                    "kp = %g, kd = %g, heading_before = %g, heading_after = %g, communication_step "
                    "= %g): nothing returned, the instance is as it was", function, output, d->time,
                    d->theta, d->omega, d->params.ki, d->params.kp, d->params.kd,
                    d->params.heading_before, d->params.heading_after, d->params.communication_step);
    return SLEIGH_DISCARD;
}

static int is_output(unsigned vr)
{
    return (vr >= CVR_TAU && vr <= CVR_NOISE_TORQUE) || vr == CVR_AMPLITUDE || vr == CVR_X_MEAN ||
           vr == CVR_Y_MEAN;
}

static int is_input(unsigned vr)
{
    return vr == CVR_THETA || vr == CVR_OMEGA || vr == CVR_X || vr == CVR_Y || vr == CVR_U;
}

static const char *input_name(unsigned vr)
{
    switch (vr) {
    case CVR_THETA: return "theta";
    case CVR_OMEGA: return "omega";
    case CVR_X: return "x";
    case CVR_U: return "u";
    default: return "y";
    }
}

SleighStatus ctrl_get_real(SleighHost *h, const char *function, const unsigned vr[], size_t nvr,
                           double value[])
{
    CtrlInstance *const c = CTRL(h);
    size_t i;
    int need_outputs = 0;
    ControllerParameters scratch = c->d.params;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        if (is_output(vr[i])) need_outputs = 1;
        else if (vr[i] == CVR_TIME && c->host.dialect->has_time_variable) continue;
        else if (!is_input(vr[i]) && real_parameter(&scratch, vr[i]) == NULL)
            return sleigh_host_error(h, function, "no Real variable has value reference %u", vr[i]);
    }
    if (need_outputs && update_outputs(c, function) != SLEIGH_OK) return SLEIGH_ERROR;
    if (need_outputs) {
        const char *bad = non_finite_output(&c->outputs, 0);
        if (bad != NULL) return discard_non_finite(c, function, bad);
    }
    for (i = 0; i < nvr; ++i) {
        const ControllerOutputs *o = &c->outputs;
        switch (vr[i]) {
        case CVR_THETA: value[i] = c->d.theta; break;
        case CVR_OMEGA: value[i] = c->d.omega; break;
        case CVR_X: value[i] = c->d.x; break;
        case CVR_Y: value[i] = c->d.y; break;
        case CVR_U: value[i] = c->d.u; break;
        case CVR_AMPLITUDE: value[i] = o->amplitude; break;
        case CVR_X_MEAN: value[i] = o->x_mean; break;
        case CVR_Y_MEAN: value[i] = o->y_mean; break;
        case CVR_TAU: value[i] = o->tau; break;
        case CVR_THETA_MEAN: value[i] = o->theta_mean; break;
        case CVR_HEADING_TORQUE: value[i] = o->heading_torque; break;
        case CVR_THETA_REFERENCE: value[i] = o->theta_reference; break;
        case CVR_FEEDFORWARD_TORQUE: value[i] = o->feedforward_torque; break;
        case CVR_NOISE_TORQUE: value[i] = o->noise_torque; break;
        case CVR_TIME: value[i] = c->d.time; break;
        default: value[i] = *real_parameter(&c->d.params, vr[i]); break;
        }
    }
    return SLEIGH_OK;
}

SleighStatus ctrl_set_real(SleighHost *h, const char *function, const unsigned vr[], size_t nvr,
                           const double value[])
{
    CtrlInstance *const c = CTRL(h);
    size_t i;
    ControllerParameters next = c->d.params;
    double inputs[5];
    const char *problem;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        double *target = real_parameter(&next, vr[i]);
        if (is_input(vr[i])) {
            if (c->d.phase == PHASE_TERMINATED)
                return sleigh_host_error(h, function, "an input cannot be set after termination");
            if (!isfinite(value[i]))
                return sleigh_host_error(h, function, "%s must be finite, got %g",
                                         input_name(vr[i]), value[i]);
        } else if (target != NULL) {
            if (c->d.phase != PHASE_INSTANTIATED && c->d.phase != PHASE_INITIALIZATION)
                return sleigh_host_error(h, function, "parameter %u is fixed: it can only be set before "
                                         "initialization ends", vr[i]);
            *target = value[i];
        } else if (is_output(vr[i])) {
            return sleigh_host_error(h, function, "value reference %u is an output (not settable)", vr[i]);
        } else if (vr[i] == CVR_TIME && c->host.dialect->has_time_variable) {
            return sleigh_host_error(h, function, "time (value reference %u) is not settable", vr[i]);
        } else {
            return sleigh_host_error(h, function, "no Real variable has value reference %u", vr[i]);
        }
    }
    problem = controller_check_scalars(&next);
    if (problem != NULL) return sleigh_host_error(h, function, "%s", problem);
    inputs[0] = c->d.theta;
    inputs[1] = c->d.omega;
    inputs[2] = c->d.x;
    inputs[3] = c->d.y;
    inputs[4] = c->d.u;
    for (i = 0; i < nvr; ++i) {
        switch (vr[i]) {
        case CVR_THETA: inputs[0] = value[i]; break;
        case CVR_OMEGA: inputs[1] = value[i]; break;
        case CVR_X: inputs[2] = value[i]; break;
        case CVR_Y: inputs[3] = value[i]; break;
        case CVR_U: inputs[4] = value[i]; break;
        default: break;
        }
    }
    c->d.params = next;
    c->d.theta = inputs[0];
    c->d.omega = inputs[1];
    c->d.x = inputs[2];
    c->d.y = inputs[3];
    c->d.u = inputs[4];
    c->outputs_valid = 0;
    return SLEIGH_OK;
}

SleighStatus ctrl_get_integer(SleighHost *h, const char *function, const unsigned vr[],
                              size_t nvr, int32_t value[])
{
    CtrlInstance *const c = CTRL(h);
    size_t i;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "vr or value is NULL with nvr = %zu", nvr);
    ControllerParameters scratch = c->d.params;
    int need_outputs = 0;
    for (i = 0; i < nvr; ++i) {
        if (vr[i] == CVR_WAYPOINTS_REACHED) {
            if (c->d.phase == PHASE_INSTANTIATED)
                return sleigh_host_error(h, function, "waypoints_reached (an output) is known from "
                                         "initialization mode on");
            need_outputs = 1;
        } else if (integer_parameter(&scratch, vr[i]) == NULL) {
            return sleigh_host_error(h, function, "no Integer variable has value reference %u", vr[i]);
        }
    }
    if (need_outputs && update_outputs(c, function) != SLEIGH_OK) return SLEIGH_ERROR;
    for (i = 0; i < nvr; ++i)
        value[i] = vr[i] == CVR_WAYPOINTS_REACHED ? (int32_t)c->outputs.waypoints_reached
                                                  : (int32_t)*integer_parameter(&scratch, vr[i]);
    return SLEIGH_OK;
}

SleighStatus ctrl_set_integer(SleighHost *h, const char *function, const unsigned vr[],
                              size_t nvr, const int32_t value[])
{
    CtrlInstance *const c = CTRL(h);
    size_t i;
    ControllerParameters next = c->d.params;
    const char *problem;
    if (nvr > 0 && (vr == NULL || value == NULL))
        return sleigh_host_error(h, function, "vr or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        int *target = integer_parameter(&next, vr[i]);
        if (vr[i] == CVR_WAYPOINTS_REACHED)
            return sleigh_host_error(h, function, "waypoints_reached (value reference %u) is an output "
                                     "(not settable)", vr[i]);
        if (target == NULL)
            return sleigh_host_error(h, function, "no Integer variable has value reference %u", vr[i]);
        if (c->d.phase != PHASE_INSTANTIATED && c->d.phase != PHASE_INITIALIZATION)
            return sleigh_host_error(h, function, "parameter %s is fixed: it can only be set before "
                                     "initialization ends", parameter_name(vr[i]));
        *target = (int)value[i];
    }
    problem = controller_check_scalars(&next);
    if (problem != NULL) {
        if (nvr == 1) return sleigh_host_error(h, function, "%s, got %d", problem, (int)value[0]);
        return sleigh_host_error(h, function, "%s", problem);
    }
    c->d.params = next;
    c->outputs_valid = 0;
    return SLEIGH_OK;
}

SleighStatus ctrl_output_derivatives(SleighHost *h, const char *function, const unsigned vr[],
                                     size_t nvr, const int32_t order[], double value[])
{
    CtrlInstance *const c = CTRL(h);
    size_t i;
    if (nvr > 0 && (vr == NULL || order == NULL || value == NULL))
        return sleigh_host_error(h, function, "vr, order or value is NULL with nvr = %zu", nvr);
    for (i = 0; i < nvr; ++i) {
        if (vr[i] != CVR_TAU)
            return sleigh_host_error(h, function, "only tau (value reference %u) has output derivatives, "
                                     "not %u", (unsigned)CVR_TAU, vr[i]);
        if (order[i] < 1 || order[i] > 2)
            return sleigh_host_error(h, function, "order must be 1 or 2 (maxOutputDerivativeOrder), got %d",
                                     (int)order[i]);
    }
    if (update_outputs(c, function) != SLEIGH_OK) return SLEIGH_ERROR;
    for (i = 0; i < nvr; ++i)
        if (!isfinite(order[i] == 1 ? c->outputs.tau_rate : c->outputs.tau_accel))
            return discard_non_finite(c, function, order[i] == 1 ? "the first derivative of tau"
                                                                 : "the second derivative of tau");
    for (i = 0; i < nvr; ++i) value[i] = order[i] == 1 ? c->outputs.tau_rate : c->outputs.tau_accel;
    return SLEIGH_OK;
}

/* ---------------------------------------------------------------- step */

SleighStatus ctrl_do_step(SleighHost *h, const char *function, double t, double step,
                          double *last_successful_time)
{
    CtrlInstance *const c = CTRL(h);
    const double tolerance = 1e-9 * (fabs(c->d.time) > 1.0 ? fabs(c->d.time) : 1.0);
    const char *bad;
    Window before;
    SpeedLoop speed_before;
    WaypointState waypoints_before;
    if (last_successful_time != NULL) *last_successful_time = c->d.time;
    if (!isfinite(t) || fabs(t - c->d.time) > tolerance)
        return sleigh_host_error(h, function, "currentCommunicationPoint %.17g is not the instance's time %.17g",
                                 t, c->d.time);
    if (!(isfinite(step) && step > 0.0))
        return sleigh_host_error(h, function, "communicationStepSize must be finite and > 0, got %g", step);
    if (!isfinite(c->d.time + step) || !(c->d.time + step > c->d.time))
        return sleigh_host_error(h, function, "t + h = %g + %g is not a later finite time", c->d.time, step);
    if (window_reserve(&c->d.window, c->host.allocate, c->host.release) != 0 ||
        waypoint_state_reserve(&c->d.waypoints, &c->d.params, c->host.allocate, c->host.release) != 0)
        return sleigh_host_error(h, function, "out of memory (sample window of %llu samples)",
                                 (unsigned long long)window_stored(&c->d.window));
    if (update_outputs(c, function) != SLEIGH_OK) return SLEIGH_ERROR;
    /* The outputs of the sample the step commits, and the window sum after it. */
    bad = non_finite_output(&c->outputs, 0);
    if (bad != NULL) return discard_non_finite(c, function, bad);
    before = c->d.window; /* committing writes only the scratch slot: this undoes it */
    speed_before = c->d.speed;
    waypoints_before = c->d.waypoints;
    controller_commit(&c->d.window, &c->d.speed, &c->d.waypoints, &c->d.params, c->d.time,
                      c->d.theta, c->d.omega, c->d.x, c->d.y, c->d.u, &c->outputs);
    if (!isfinite(c->d.window.cursor.sum + c->d.window.cursor.compensation) ||
        !isfinite(c->d.waypoints.x.cursor.sum + c->d.waypoints.x.cursor.compensation) ||
        !isfinite(c->d.waypoints.y.cursor.sum + c->d.waypoints.y.cursor.compensation)) {
        c->d.window = before;
        c->d.speed = speed_before;
        c->d.waypoints = waypoints_before;
        return discard_non_finite(c, function, "the window's integral of theta");
    }
    sleigh_host_log(h, SLEIGH_OK, LOG_CALLS,
                    "%s: sample (t = %.17g, theta = %.17g, omega = %.17g), step %.17g", function,
                    c->d.time, c->d.theta, c->d.omega, step);
    c->d.time = c->d.time + step;
    c->outputs_valid = 0;
    if (last_successful_time != NULL) *last_successful_time = c->d.time;
    return SLEIGH_OK;
}

/* ------------------------------------------------------------ the model */

const SleighModel CTRL_MODEL = {
    .instance_noun = "instance", .interfaces = SLEIGH_INTERFACE_BIT(SLEIGH_CS),
    .instance_size = sizeof(CtrlInstance), .state_size = sizeof(CtrlData),
    /* loggingOn alone: errors and discards only; the per-step lines of
     * logCalls only when named in SetDebugLogging (a line costs ~20 times a step). */
    .logging_on = 0u,
    .init = ctrl_init, .reset = ctrl_reset, .release = ctrl_release,
    .save = ctrl_save, .restore = ctrl_restore, .drop = ctrl_drop,
    .serial_size = ctrl_serial_size, .encode = ctrl_encode, .decode = ctrl_decode,
    .start = ctrl_setup, .exit_initialization = ctrl_exit_initialization,
    .terminate = ctrl_terminate, .do_step = ctrl_do_step,
    .output_derivatives = ctrl_output_derivatives};
