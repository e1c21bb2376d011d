/* A C host for valgrind of the native master (harness/native/master.c): dlopen the plant,
 * the controller and the master; every kind of bad argument refused before any FMI call;
 * the turn's closed loop (300 s at 0.05 s) through sleigh_master_run, Gauss-Seidel, three
 * times (fmi2Reset between; the third with the connections listed in another order, which
 * the dependency order undoes: bit for bit the same), once Jacobi; then a run whose
 * controller refuses its first doStep (started at t = 1 on a grid from 0): the failure must
 * name the controller's fmi2DoStep at point 0; with an FMI 3.0 plant too, the turn on it
 * (tau held) and derivatives into it refused.  Exit 0 when every check holds.
 *
 * usage: master_driver PLANT.so CONTROLLER.so MASTER.so [FMI3-PLANT.so]
 */
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi3FunctionTypes.h"
#include "driver_check.h"
#include "master.h" /* the structures and the entry points of harness/native/master.c */
#include "sleigh_variables.h" /* SLEIGH_GUID */

#define CONTROLLER_GUID "{5d1c7f0e-2b8a-4c63-9f47-0a6e3b9d2c18}"
#define POINTS 6001
#define PLANT_WIDTH 9
#define CONTROLLER_WIDTH 3

typedef struct {
    SleighMasterApi loop;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetIntegerTYPE *set_integer;
} Fmi2;


#include "dl_load.h" /* open_or_die, load */

static void load_fmi2(void *library, Fmi2 *api) {
    memset(api, 0, sizeof *api);
    api->loop.fmi_version = 2;
    load(library, "fmi2SetReal", &api->loop.set_real);
    load(library, "fmi2GetReal", &api->loop.get_real);
    load(library, "fmi2SetRealInputDerivatives", &api->loop.set_input_derivatives);
    load(library, "fmi2GetRealOutputDerivatives", &api->loop.get_output_derivatives);
    load(library, "fmi2DoStep", &api->loop.do_step);
    load(library, "fmi2GetInteger", &api->loop.get_integer);
    load(library, "fmi2Instantiate", &api->instantiate);
    load(library, "fmi2FreeInstance", &api->free_instance);
    load(library, "fmi2SetupExperiment", &api->setup_experiment);
    load(library, "fmi2EnterInitializationMode", &api->enter_init);
    load(library, "fmi2ExitInitializationMode", &api->exit_init);
    load(library, "fmi2Terminate", &api->terminate);
    load(library, "fmi2Reset", &api->reset);
    load(library, "fmi2SetInteger", &api->set_integer);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)status; (void)category; (void)message;
}

/* Initialise the controller at `start` with the turn's parameters (law 1, K_I = 0.003). */
static int start_controller(const Fmi2 *api, fmi2Component c, double start) {
    const fmi2ValueReference vr[8] = {10, 11, 12, 14, 18, 19, 20, 21};
    const double values[8] = {-1.14, 1.0, 0.0, 0.003, 150.0, 0.0, 1.5707963267948966, 0.05};
    const fmi2ValueReference law_vr = 13;
    const fmi2Integer law = 1;
    /* the stop-time rule of harness/native/master.py: stop = the grid's last point */
    return api->setup_experiment(c, fmi2False, 0.0, start, fmi2True, 300.0) == fmi2OK &&
           api->enter_init(c) == fmi2OK && api->loop.set_real(c, vr, 8, values) == fmi2OK &&
           api->set_integer(c, &law_vr, 1, &law) == fmi2OK && api->exit_init(c) == fmi2OK;
}

static int start_plant(const Fmi2 *api, fmi2Component p) {
    return api->setup_experiment(p, fmi2False, 0.0, 0.0, fmi2True, 300.0) == fmi2OK &&
           api->enter_init(p) == fmi2OK && api->exit_init(p) == fmi2OK;
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                    fmi3String message) {
    (void)env; (void)status; (void)category; (void)message;
}

/* The turn on an FMI 3.0 plant (tau held: no input derivatives in FMI 3.0) with the FMI 2.0
 * controller; derivatives into the FMI 3.0 plant are refused before any call. */
static void fmi3_plant_turn(const char *path, SleighMasterRunTYPE *run, const Fmi2 *controller_api,
                            fmi2Component controller, const SleighMasterConnection *connections,
                            const double *grid) {
    static double plant_rows[POINTS * 2], controller_rows[POINTS * CONTROLLER_WIDTH];
    const fmi3ValueReference plant_recorded[2] = {3, 16};
    const fmi2ValueReference controller_recorded[CONTROLLER_WIDTH] = {2, 3, 4};
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3FreeInstanceTYPE *free_instance;
    SleighMasterApi api;
    SleighMasterConnection held[3];
    SleighMasterFailure failure;
    void *library = open_or_die(path);
    memset(&api, 0, sizeof api);
    api.fmi_version = 3;
    load(library, "fmi3SetFloat64", &api.set_float64);
    load(library, "fmi3GetFloat64", &api.get_float64);
    load(library, "fmi3DoStep", &api.do_step3);
    load(library, "fmi3InstantiateCoSimulation", &instantiate);
    load(library, "fmi3EnterInitializationMode", &enter_init);
    load(library, "fmi3ExitInitializationMode", &exit_init);
    load(library, "fmi3Terminate", &terminate);
    load(library, "fmi3FreeInstance", &free_instance);
    fmi3Instance plant = instantiate("plant3", SLEIGH_GUID, "", fmi3False, fmi3False, fmi3False,
                                     fmi3False, NULL, 0, NULL, logger3, NULL);
    CHECK(plant != NULL);
    if (plant == NULL) return;
    const SleighMasterInstance instances[2] = {
        {.api = &api, .component = plant, .recorded = plant_recorded, .recorded_count = 2,
         .record = plant_rows},
        {.api = &controller_api->loop, .component = controller,
         .recorded = controller_recorded, .recorded_count = CONTROLLER_WIDTH,
         .record = controller_rows}};
    CHECK(run(instances, 2, connections, 3, 0, grid, POINTS, NULL, &failure) ==
              SLEIGH_MASTER_BAD_ARGUMENT &&
          strstr(failure.message, "FMI 3.0") != NULL);
    memcpy(held, connections, sizeof held);
    held[2].derivatives = 0;
    CHECK(controller_api->reset(controller) == fmi2OK);
    CHECK(enter_init(plant, fmi3False, 0.0, 0.0, fmi3True, 300.0) == fmi3OK &&
          exit_init(plant) == fmi3OK);
    CHECK(start_controller(controller_api, controller, 0.0));
    CHECK(run(instances, 2, held, 3, 0, grid, POINTS, NULL, &failure) == fmi2OK);
    double theta_mean = controller_rows[(POINTS - 1) * CONTROLLER_WIDTH + 1];
    CHECK(isfinite(theta_mean) && fabs(theta_mean - 1.5707963267948966) < 0.1);
    terminate(plant);
    free_instance(plant);
    dlclose(library);
}

/* The caller's bad arguments: each refused with SLEIGH_MASTER_BAD_ARGUMENT, no FMI call. */
static void bad_arguments(SleighMasterRunTYPE *run, const SleighMasterInstance *instances,
                          const SleighMasterConnection *connections, const double *grid) {
    SleighMasterInstance changed[2];
    SleighMasterConnection links[3];
    SleighMasterFailure failure;
    const double backwards[3] = {0.0, 0.1, 0.05};
    const double not_finite[2] = {0.0, NAN};
    CHECK(run(instances, 2, connections, 3, 0, grid, 3, NULL, NULL) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 0, connections, 3, 0, grid, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT && failure.call == CALL_ARGUMENTS);
    CHECK(run(instances, SLEIGH_MASTER_MAX_INSTANCES + 1, connections, 3, 0, grid, 3, NULL,
              &failure) == SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(NULL, 2, connections, 3, 0, grid, 3, NULL, &failure) == SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, NULL, 3, 0, grid, 3, NULL, &failure) == SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, SLEIGH_MASTER_MAX_CONNECTIONS + 1, 0, grid, 3, NULL,
              &failure) == SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, 3, 2, grid, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, 3, 0, grid, 0, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, 3, 0, NULL, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, 3, 0, grid, (size_t)-1, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    CHECK(run(instances, 2, connections, 3, 0, backwards, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT && strstr(failure.message, "grid[2]") != NULL);
    CHECK(run(instances, 2, connections, 3, 1, not_finite, 2, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    memcpy(links, connections, sizeof links);
    links[1].target = 2;
    CHECK(run(instances, 2, links, 3, 0, grid, 3, NULL, &failure) == SLEIGH_MASTER_BAD_ARGUMENT &&
          strstr(failure.message, "connection 1") != NULL);
    memcpy(links, connections, sizeof links);
    links[0].feedthrough = 1; /* plant.theta now depends on tau, and tau on theta */
    CHECK(run(instances, 2, links, 3, 0, grid, 3, NULL, &failure) == SLEIGH_MASTER_BAD_ARGUMENT &&
          strstr(failure.message, "algebraic loop") != NULL);
    memcpy(changed, instances, sizeof changed);
    changed[1].recorded_count = SLEIGH_MASTER_MAX_RECORDED + 1;
    CHECK(run(changed, 2, connections, 3, 0, grid, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    memcpy(changed, instances, sizeof changed);
    changed[0].record = NULL;
    CHECK(run(changed, 2, connections, 3, 0, grid, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
    memcpy(changed, instances, sizeof changed);
    changed[0].api = NULL;
    CHECK(run(changed, 2, connections, 3, 0, grid, 3, NULL, &failure) ==
          SLEIGH_MASTER_BAD_ARGUMENT);
}

int main(int argc, char **argv) {
    static double grid[POINTS], plant_rows[POINTS * PLANT_WIDTH];
    static double controller_rows[POINTS * CONTROLLER_WIDTH], rates[POINTS * 3 * 2];
    const fmi2ValueReference plant_recorded[PLANT_WIDTH] = {1, 2, 3, 4, 5, 6, 7, 15, 16};
    const fmi2ValueReference controller_recorded[CONTROLLER_WIDTH] = {2, 3, 4};
    /* the controller's Integer law (13, a parameter: 1) and waypoints_reached (35: 0) */
    const fmi2ValueReference controller_integers[2] = {13, 35};
    static int32_t controller_integer_rows[POINTS * 2];
    /* plant.theta (3), plant.omega (2) -> controller.theta (0), .omega (1); tau 2 -> 0 */
    const SleighMasterConnection connections[3] = {
        {.source = 0, .target = 1, .source_vr = 3, .target_vr = 0, .feedthrough = 0},
        {.source = 0, .target = 1, .source_vr = 2, .target_vr = 1, .feedthrough = 0},
        {.source = 1, .target = 0, .source_vr = 2, .target_vr = 0, .feedthrough = 1,
         .derivatives = 1}};
    /* the same, the tau connection first: the Gauss-Seidel order puts it last */
    const SleighMasterConnection shuffled[3] = {connections[2], connections[0], connections[1]};
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Fmi2 plant_api, controller_api;
    SleighMasterRunTYPE *run;
    int (*abi)(void);
    SleighMasterFailure failure;
    double first_theta_mean, jacobi_theta_mean;
    size_t k;
    int round;
    if (argc != 4 && argc != 5) {
        fprintf(stderr, "usage: %s PLANT.so CONTROLLER.so MASTER.so [FMI3-PLANT.so]\n", argv[0]);
        return 2;
    }
    void *plant_library = open_or_die(argv[1]);
    void *controller_library = open_or_die(argv[2]);
    void *master_library = open_or_die(argv[3]);
    load_fmi2(plant_library, &plant_api);
    load_fmi2(controller_library, &controller_api);
    load(master_library, "sleigh_master_run", &run);
    load(master_library, "sleigh_master_abi", &abi);
    CHECK(abi() == SLEIGH_MASTER_ABI);
    for (k = 0; k < POINTS; ++k) grid[k] = 0.05 * (double)k;

    fmi2Component plant = plant_api.instantiate("plant", fmi2CoSimulation, SLEIGH_GUID, "",
                                                &callbacks, fmi2False, fmi2False);
    fmi2Component controller = controller_api.instantiate(
        "controller", fmi2CoSimulation, CONTROLLER_GUID, "", &callbacks, fmi2False, fmi2False);
    if (plant == NULL || controller == NULL) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 2;
    }
    const SleighMasterInstance instances[2] = {
        {.api = &plant_api.loop, .component = plant, .recorded = plant_recorded,
         .recorded_count = PLANT_WIDTH, .record = plant_rows},
        {.api = &controller_api.loop, .component = controller, .recorded = controller_recorded,
         .recorded_count = CONTROLLER_WIDTH, .record = controller_rows,
         .recorded_integers = controller_integers, .recorded_integer_count = 2,
         .integer_record = controller_integer_rows}};
    bad_arguments(run, instances, connections, grid);
    first_theta_mean = NAN;
    for (round = 0; round < 3; ++round) {
        if (round > 0) {
            CHECK(plant_api.reset(plant) == fmi2OK);
            CHECK(controller_api.reset(controller) == fmi2OK);
        }
        CHECK(start_plant(&plant_api, plant));
        CHECK(start_controller(&controller_api, controller, 0.0));
        CHECK(run(instances, 2, round == 2 ? shuffled : connections, 3, 0, grid, POINTS, rates,
                  &failure) == fmi2OK);
        CHECK(failure.status == fmi2OK && failure.instance == -1);
        double theta_mean = controller_rows[(POINTS - 1) * CONTROLLER_WIDTH + 1];
        CHECK(isfinite(theta_mean) && fabs(theta_mean - 1.5707963267948966) < 0.1);
        CHECK(rates[(POINTS / 2) * 6 + (round == 2 ? 0 : 4)] != 0.0); /* tau's rate recorded */
        CHECK(rates[(POINTS / 2) * 6 + (round == 2 ? 2 : 0)] == 0.0); /* none on theta */
        CHECK(controller_integer_rows[0] == 1 && controller_integer_rows[1] == 0 &&
              controller_integer_rows[(POINTS - 1) * 2] == 1 &&
              controller_integer_rows[(POINTS - 1) * 2 + 1] == 0); /* Integer outputs recorded */
        if (round == 0) first_theta_mean = theta_mean;
        else CHECK(theta_mean == first_theta_mean); /* a reset run repeats bit for bit */
    }
    /* Jacobi: the step-delayed exchange differs from Gauss-Seidel, a little. */
    CHECK(plant_api.reset(plant) == fmi2OK && controller_api.reset(controller) == fmi2OK);
    CHECK(start_plant(&plant_api, plant));
    CHECK(start_controller(&controller_api, controller, 0.0));
    CHECK(run(instances, 2, connections, 3, 1, grid, POINTS, NULL, &failure) == fmi2OK);
    jacobi_theta_mean = controller_rows[(POINTS - 1) * CONTROLLER_WIDTH + 1];
    CHECK(fabs(jacobi_theta_mean - first_theta_mean) < 1e-3 &&
          jacobi_theta_mean != first_theta_mean);
    /* The controller started at t = 1, the grid at 0: its first doStep refuses. */
    CHECK(plant_api.reset(plant) == fmi2OK && controller_api.reset(controller) == fmi2OK);
    CHECK(start_plant(&plant_api, plant));
    CHECK(start_controller(&controller_api, controller, 1.0));
    CHECK(run(instances, 2, connections, 3, 0, grid, POINTS, rates, &failure) == fmi2Error);
    CHECK(failure.instance == 1 && failure.call == CALL_DO_STEP && failure.point == 0);

    if (argc == 5) fmi3_plant_turn(argv[4], run, &controller_api, controller, connections, grid);

    plant_api.terminate(plant);
    controller_api.terminate(controller);
    plant_api.free_instance(plant);
    controller_api.free_instance(controller);
    dlclose(master_library);
    dlclose(controller_library);
    dlclose(plant_library);
    return CHECKS_DONE("native master: bad arguments refused, 3 Gauss-Seidel runs (one with the "
                       "connections shuffled) and a Jacobi run of %d points, a refused controller "
                       "step%s\n", POINTS, argc == 5 ? ", the turn on an FMI 3.0 plant" : "");
}
