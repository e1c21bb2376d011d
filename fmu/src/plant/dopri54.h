/*
 * Adaptive explicit Runge-Kutta integrator: the Dormand-Prince 5(4) pair
 * with local extrapolation (fifth-order solution, fourth-order error
 * estimate) and a PI step-size controller.  Generic: knows nothing of the
 * sleigh or of FMI.  No allocation, no globals; dimension <= DOPRI_MAX_DIM.
 */
#ifndef DOPRI54_H
#define DOPRI54_H

#define DOPRI_MAX_DIM 16

typedef void (*DopriRhs)(void *context, double time, const double *state,
                         double *derivative);

typedef struct {
    double rel_tol;
    double abs_tol;
    long max_steps;          /* accepted + rejected steps per call, > 0 */
    int error_dim;           /* the first error_dim components control the step (its error
                              * norm and the starting step); 0: all.  The others ride along:
                              * the controlled ones are then bit for bit what they are when
                              * integrated alone, e.g. a state with its variational equations. */
} DopriSettings;

typedef struct {
    long rhs_evaluations;
    long accepted_steps;
    long rejected_steps;
} DopriStats;

typedef enum {
    DOPRI_SUCCESS = 0,
    DOPRI_NONFINITE,         /* the right-hand side kept producing inf/NaN */
    DOPRI_STEP_UNDERFLOW,    /* the step size fell below the time resolution */
    DOPRI_TOO_MANY_STEPS,    /* max_steps reached before t_end */
    DOPRI_BAD_ARGUMENT
} DopriStatus;

/*
 * Integrate from *time to t_end (> *time), landing exactly on t_end.
 * state: in/out; on failure it holds the last accepted state and *time
 * the time of that state.  *step_hint: in, the step to try first (<= 0:
 * estimate one); out, the step proposed for the next call (not truncated by
 * t_end).  stats may be NULL; counts are added to it.
 */
DopriStatus dopri54_integrate(DopriRhs rhs, void *context, int dim,
                              double *time, double t_end, double *state,
                              double *step_hint, const DopriSettings *settings,
                              DopriStats *stats);

/* First same as last across calls: f(t_end, y(t_end)) of a successful call (valid = 1), for
 * a next call that starts from that very point (the caller keeps it only while the time,
 * state and right-hand side are unchanged, bit for bit), whose first stage it then is
 * instead of an evaluation: the same numbers, one evaluation less per call. */
typedef struct {
    int valid;
    double f[DOPRI_MAX_DIM];
} DopriFsal;

/* dopri54_integrate with fsal (may be NULL): in, f(*time, state) when fsal->valid; out, the
 * derivative at the end (valid on success, else 0). */
DopriStatus dopri54_integrate_fsal(DopriRhs rhs, void *context, int dim,
                                   double *time, double t_end, double *state,
                                   double *step_hint, const DopriSettings *settings,
                                   DopriStats *stats, DopriFsal *fsal);

const char *dopri54_status_message(DopriStatus status);

#endif
