/* A C host for valgrind of the shooting kernel (harness/native/shooting.c, issue 20):
 * dlopen the plant and the kernel, then through sleigh_shooting_run: a settling from rest
 * (8 periods), period maps of 3 states in one call (the second repeating the first bit for
 * bit), a sampled period (257 points), runs whose FMU call fails (a state of 1e300: NaN
 * rows, the next run fine), and refused arguments (NULL pointers, no points, a NaN step or
 * time, absurd sizes: SLEIGH_SHOOTING_BAD_ARGUMENT, no FMI call), the sampled period with
 * its measures (sleigh_shooting_measured_period), and the warm Newton
 * (sleigh_shooting_warm_newton) from a perturbed cycle, from a state the FMU fails on, and with
 * refused arguments.  Exit 0 when every check holds.
 *
 * usage: shooting_driver PLANT.so SHOOTING.so
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "driver_check.h"
#include "shooting.h" /* the structures and the entry point of harness/native/shooting.c */
#include "sleigh_variables.h" /* SLEIGH_GUID */

#define START_COUNT 17
#define WARM_COUNT (START_COUNT + 1) /* and the plant's sensitivities switch (vr 30) */
#define SAMPLES 257
#define PI 3.14159265358979323846

#include "dl_load.h" /* open_or_die, load */

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category; (void)message;
}

int main(int argc, char **argv) {
    /* START_NAMES + STATE_NAMES of harness/fmu/plant.py; A = 2, Omega = 1. */
    const fmi2ValueReference start_vr[START_COUNT] = {20, 21, 22, 23, 24, 25, 26, 27, 28,
                                                      29, 1, 2, 3, 4, 5, 6, 7};
    const double rest[START_COUNT] = {1.0, 1.0, 0.5, 1.0, 0.5, 2.0, 1.0, 0.0, 1e-10, 1e-12,
                                      0, 0, 0, 0, 0, 0, 0};
    const fmi2ValueReference uw_vr[2] = {1, 2};
    /* The warm Newton's: START_NAMES + STATE_NAMES + sensitivities = 1; it reads u, omega and
     * du_du0, du_domega0, domega_du0, domega_domega0. */
    const fmi2ValueReference warm_vr[WARM_COUNT] = {20, 21, 22, 23, 24, 25, 26, 27, 28,
                                                    29, 1, 2, 3, 4, 5, 6, 7, 30};
    const fmi2ValueReference map_vr[6] = {1, 2, 31, 32, 33, 34};
    const fmi2ValueReference state_vr[7] = {1, 2, 3, 4, 5, 6, 7};
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    static double starts[3 * START_COUNT], images[3 * 2], samples[SAMPLES * 7];
    double times[SAMPLES], settled[2], nan_times[2] = {0.0, NAN};
    const double period = 2.0 * PI;
    SleighShootingApi api;
    SleighShootingFailure failure;
    int (*abi)(void);
    SleighShootingRunTYPE *run;
    SleighShootingWarmNewtonTYPE *warm;
    SleighShootingMeasuredPeriodTYPE *measured;
    SleighCycleMeasuresWorkspaceTYPE *workspace_size;
    SleighWarmSettings settings;
    SleighWarmResult result;
    double cycle[2], scratch[WARM_COUNT];
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2TerminateTYPE *terminate;
    size_t k, r;
    if (argc != 3) {
        fprintf(stderr, "usage: %s PLANT.so SHOOTING.so\n", argv[0]);
        return 2;
    }
    void *plant_library = open_or_die(argv[1]);
    void *kernel_library = open_or_die(argv[2]);
    load(plant_library, "fmi2Reset", &api.reset);
    load(plant_library, "fmi2SetupExperiment", &api.setup_experiment);
    load(plant_library, "fmi2EnterInitializationMode", &api.enter_initialization_mode);
    load(plant_library, "fmi2ExitInitializationMode", &api.exit_initialization_mode);
    load(plant_library, "fmi2SetReal", &api.set_real);
    load(plant_library, "fmi2GetReal", &api.get_real);
    load(plant_library, "fmi2DoStep", &api.do_step);
    load(plant_library, "fmi2Instantiate", &instantiate);
    load(plant_library, "fmi2FreeInstance", &free_instance);
    load(plant_library, "fmi2Terminate", &terminate);
    load(kernel_library, "sleigh_shooting_abi", &abi);
    load(kernel_library, "sleigh_shooting_run", &run);
    load(kernel_library, "sleigh_shooting_warm_newton", &warm);
    load(kernel_library, "sleigh_shooting_measured_period", &measured);
    load(kernel_library, "sleigh_cycle_measures_workspace", &workspace_size);
    CHECK(abi() == SLEIGH_SHOOTING_ABI);

    fmi2Component plant = instantiate("plant", fmi2CoSimulation, SLEIGH_GUID, "", &callbacks,
                                      fmi2False, fmi2False);
    if (plant == NULL) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 2;
    }
    /* 8 periods from rest (the instance's first start: no fmi2Reset). */
    CHECK(run(&api, plant, 0, start_vr, START_COUNT, rest, 1, NULL, period, 9, uw_vr, 2, 0,
              settled, &failure) == fmi2OK);
    CHECK(failure.failed_runs == 0 && isfinite(settled[0]) && isfinite(settled[1]));
    CHECK(fabs(failure.time - 8.0 * period) < 1e-9);
    /* Period maps of three states in one call; runs 0 and 2 start from the same state. */
    for (r = 0; r < 3; ++r) {
        memcpy(starts + r * START_COUNT, rest, sizeof rest);
        starts[r * START_COUNT + 10] = settled[0] + (r == 1 ? 1e-6 : 0.0);
        starts[r * START_COUNT + 11] = settled[1];
    }
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, starts, 3, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) == fmi2OK);
    CHECK(images[0] == images[4] && images[1] == images[5] && images[0] != images[2]);
    /* The sampled period at 257 points. */
    for (k = 0; k < SAMPLES; ++k) times[k] = (double)k * (period / (SAMPLES - 1));
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, starts, 1, times, NAN, SAMPLES, state_vr,
              7, 1, samples, &failure) == fmi2OK);
    /* u(T) of 256 steps against the one-step period map: the same to the FMU's tolerance. */
    CHECK(samples[0] == starts[10]
          && fabs(samples[(SAMPLES - 1) * 7] - images[0]) < 1e-8 * fabs(images[0]));
    /* The same sampled period with its measures in one call (sleigh_shooting_measured_period):
     * u_0 is the mean of the samples' u, theta(T) - theta(0) theirs; a workspace too small, a
     * count that is not a power of two plus one: refused. */
    {
        static double workspace[1 + 3 * 16 * 256 + 2 * 256 + SAMPLES * 7];
        const size_t size = sizeof workspace / sizeof workspace[0];
        double measures[SLEIGH_CYCLE_MEASURES], mean = 0.0;
        CHECK(workspace_size(SAMPLES, 16) + SAMPLES * 7 == size);
        CHECK(measured(&api, plant, 1, start_vr, START_COUNT, starts, times, SAMPLES, state_vr, 7,
                       16, 1e-9, workspace, size, measures, &failure) == fmi2OK);
        for (k = 0; k + 1 < SAMPLES; ++k) mean += samples[k * 7];
        mean /= (double)(SAMPLES - 1);
        CHECK(fabs(measures[0] - mean) <= 1e-14 * fabs(mean) && measures[1] > 0.0
              && measures[2] > 0.0 && measures[6] == samples[(SAMPLES - 1) * 7 + 2] - samples[2]);
        CHECK(measured(&api, plant, 1, start_vr, START_COUNT, starts, times, SAMPLES, state_vr, 7,
                       16, 1e-9, workspace, size - 1, measures, &failure)
              == SLEIGH_SHOOTING_BAD_ARGUMENT);
        CHECK(measured(&api, plant, 1, start_vr, START_COUNT, starts, times, SAMPLES - 1, state_vr,
                       7, 16, 1e-9, workspace, size, measures, &failure)
              == SLEIGH_SHOOTING_BAD_ARGUMENT);
    }
    /* A failing run (u = w = 1e300) between two good ones: NaN rows, the next run fine. */
    starts[START_COUNT + 10] = 1e300;
    starts[START_COUNT + 11] = 1e300;
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, starts, 3, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) >= fmi2Discard);
    CHECK(failure.failed_runs == 1 && failure.run == 1 && failure.completed_steps == 0);
    CHECK(isnan(images[2]) && isnan(images[3]) && images[0] == images[4]);
    /* The same failure while sampling: the rows of that run are NaN. */
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, starts + START_COUNT, 1, times, NAN,
              SAMPLES, state_vr, 7, 1, samples, &failure) >= fmi2Discard);
    CHECK(isnan(samples[0]) && isnan(samples[SAMPLES * 7 - 1]));
    /* Refused arguments: no FMI call, an error status. */
    CHECK(run(NULL, plant, 1, start_vr, START_COUNT, rest, 1, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(failure.status == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, NULL, 1, start_vr, START_COUNT, rest, 1, NULL, period, 2, uw_vr, 2, 0,
              images, NULL) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, NULL, period, 0, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 0, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, NULL, NAN, 2, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, nan_times, 0.0, 2, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, NULL, START_COUNT, rest, 1, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, NULL, period, 2, uw_vr, 2, 0,
              NULL, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, (size_t)1 << 40, NULL, period, 2,
              uw_vr, 2, 0, images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, NULL, period, (size_t)1 << 40,
              uw_vr, 2, 0, images, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    /* The warm Newton (limit_cycle.py's constants) from a cycle 1e-3 off the settled state:
     * Newton with the FMU's monodromy converges to 1e-10, one period an iteration. */
    settings.tol = 1e-10;
    settings.polish_floor = 1e-14;
    settings.polish_factor = 10.0;
    settings.divergence_factor = 10.0;
    settings.max_step_relative = 2.0;
    settings.residual_scale_floor = 1e-300;
    settings.resolution_limit = 1e-12;
    settings.forced_scale = 2.0 / 2.5;
    settings.max_iterations = 40;
    settings.polish_iterations = 3;
    settings.check_resolution = 1;
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, rest, 1, NULL, period, 41, uw_vr, 2, 0,
              cycle, &failure) == fmi2OK);
    cycle[0] *= 1.001;
    memcpy(scratch, rest, sizeof rest);
    scratch[START_COUNT] = 1.0;
    CHECK(warm(&api, plant, 1, warm_vr, WARM_COUNT, scratch, 10, map_vr, period, cycle,
               &settings, &result, &failure) == fmi2OK);
    CHECK(result.reached_tol && result.residual <= 1e-10 && result.has_monodromy);
    CHECK(result.periods == (size_t)result.iterations + 1 && failure.failed_runs == 0);
    CHECK(fabs(failure.time - period) < 1e-9);
    /* From u = w = 1e300: the first period map fails (NaN), no step, not converged. */
    cycle[0] = cycle[1] = 1e300;
    CHECK(warm(&api, plant, 1, warm_vr, WARM_COUNT, scratch, 10, map_vr, period, cycle,
               &settings, &result, &failure) >= fmi2Discard);
    CHECK(!result.reached_tol && result.iterations == 0 && result.periods == 1);
    CHECK(failure.failed_runs == 1 && isnan(result.image[0]) && isinf(result.residual));
    /* Refused: no api, u's index past the start values, a NaN period. */
    CHECK(warm(NULL, plant, 1, warm_vr, WARM_COUNT, scratch, 10, map_vr, period, cycle,
               &settings, &result, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(warm(&api, plant, 1, warm_vr, WARM_COUNT, scratch, WARM_COUNT - 1, map_vr, period,
               cycle, &settings, &result, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    CHECK(warm(&api, plant, 1, warm_vr, WARM_COUNT, scratch, 10, map_vr, NAN, cycle,
               &settings, &result, &failure) == SLEIGH_SHOOTING_BAD_ARGUMENT);
    /* The instance still shoots after all that. */
    CHECK(run(&api, plant, 1, start_vr, START_COUNT, starts, 1, NULL, period, 2, uw_vr, 2, 0,
              images, &failure) == fmi2OK);
    CHECK(isfinite(images[0]) && isfinite(images[1]));

    terminate(plant);
    free_instance(plant);
    dlclose(kernel_library);
    dlclose(plant_library);
    return CHECKS_DONE("shooting kernel: settling, period maps, a sampled period and its "
                       "measures, failing runs, refused arguments, the warm Newton\n");
}
