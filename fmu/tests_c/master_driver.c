/* A C host for valgrind of the native master (harness/native/master.c, issue 13): dlopen
 * the plant, the controller and the master, run the turn's closed loop (300 s at 0.05 s)
 * through sleigh_master_run twice (fmi2Reset between), then a run whose controller
 * refuses its first doStep (started at t = 1 on a grid from 0): the failure must name the
 * controller's fmi2DoStep at point 0.  Exit 0 when every check holds.
 *
 * usage: master_driver PLANT.so CONTROLLER.so MASTER.so
 */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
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


static void *open_or_die(const char *path) {
    void *library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        exit(2);
    }
    return library;
}

/* POSIX guarantees the object-to-function pointer conversion of dlsym. */
static void load(void *library, const char *name, void *field) {
    void *address = dlsym(library, name);
    if (address == NULL) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    memcpy(field, &address, sizeof address);
}

static void load_fmi2(void *library, Fmi2 *api) {
    load(library, "fmi2SetReal", &api->loop.set_real);
    load(library, "fmi2GetReal", &api->loop.get_real);
    load(library, "fmi2SetRealInputDerivatives", &api->loop.set_input_derivatives);
    load(library, "fmi2GetRealOutputDerivatives", &api->loop.get_output_derivatives);
    load(library, "fmi2DoStep", &api->loop.do_step);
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
    return api->setup_experiment(c, fmi2False, 0.0, start, fmi2False, 0.0) == fmi2OK &&
           api->enter_init(c) == fmi2OK && api->loop.set_real(c, vr, 8, values) == fmi2OK &&
           api->set_integer(c, &law_vr, 1, &law) == fmi2OK && api->exit_init(c) == fmi2OK;
}

static int start_plant(const Fmi2 *api, fmi2Component p) {
    return api->setup_experiment(p, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK &&
           api->enter_init(p) == fmi2OK && api->exit_init(p) == fmi2OK;
}

int main(int argc, char **argv) {
    static double grid[POINTS], plant_rows[POINTS * PLANT_WIDTH];
    static double controller_rows[POINTS * CONTROLLER_WIDTH];
    const fmi2ValueReference plant_recorded[PLANT_WIDTH] = {1, 2, 3, 4, 5, 6, 7, 15, 16};
    const fmi2ValueReference controller_recorded[CONTROLLER_WIDTH] = {2, 3, 4};
    const SleighMasterLinks links = {3, 2, 0, 0, 1, 2};
    const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Fmi2 plant_api, controller_api;
    SleighMasterRunTYPE *run;
    int (*abi)(void);
    SleighMasterFailure failure;
    double first_theta_mean;
    size_t k;
    int round;
    if (argc != 4) {
        fprintf(stderr, "usage: %s PLANT.so CONTROLLER.so MASTER.so\n", argv[0]);
        return 2;
    }
    void *plant_library = open_or_die(argv[1]);
    void *controller_library = open_or_die(argv[2]);
    void *master_library = open_or_die(argv[3]);
    load_fmi2(plant_library, &plant_api);
    load_fmi2(controller_library, &controller_api);
    load(master_library, "sleigh_master_run", &run);
    load(master_library, "sleigh_master_abi", &abi);
    CHECK(abi() == 1);
    for (k = 0; k < POINTS; ++k) grid[k] = 0.05 * (double)k;

    fmi2Component plant = plant_api.instantiate("plant", fmi2CoSimulation, SLEIGH_GUID, "",
                                                &callbacks, fmi2False, fmi2False);
    fmi2Component controller = controller_api.instantiate(
        "controller", fmi2CoSimulation, CONTROLLER_GUID, "", &callbacks, fmi2False, fmi2False);
    if (plant == NULL || controller == NULL) {
        fprintf(stderr, "fmi2Instantiate failed\n");
        return 2;
    }
    first_theta_mean = NAN;
    for (round = 0; round < 2; ++round) {
        if (round > 0) {
            CHECK(plant_api.reset(plant) == fmi2OK);
            CHECK(controller_api.reset(controller) == fmi2OK);
        }
        CHECK(start_plant(&plant_api, plant));
        CHECK(start_controller(&controller_api, controller, 0.0));
        CHECK(run(&plant_api.loop, plant, &controller_api.loop, controller, &links, 1, grid,
                  POINTS, plant_recorded, PLANT_WIDTH, plant_rows, controller_recorded,
                  CONTROLLER_WIDTH, controller_rows, &failure) == fmi2OK);
        CHECK(failure.status == fmi2OK && failure.instance == -1);
        double theta_mean = controller_rows[(POINTS - 1) * CONTROLLER_WIDTH + 1];
        CHECK(isfinite(theta_mean) && fabs(theta_mean - 1.5707963267948966) < 0.1);
        if (round == 0) first_theta_mean = theta_mean;
        else CHECK(theta_mean == first_theta_mean); /* a reset run repeats bit for bit */
    }
    /* The controller started at t = 1, the grid at 0: its first doStep refuses. */
    CHECK(plant_api.reset(plant) == fmi2OK && controller_api.reset(controller) == fmi2OK);
    CHECK(start_plant(&plant_api, plant));
    CHECK(start_controller(&controller_api, controller, 1.0));
    CHECK(run(&plant_api.loop, plant, &controller_api.loop, controller, &links, 1, grid, POINTS,
              plant_recorded, PLANT_WIDTH, plant_rows, controller_recorded, CONTROLLER_WIDTH,
              controller_rows, &failure) == fmi2Error);
    CHECK(failure.instance == 1 && failure.call == 4 && failure.point == 0);

    plant_api.terminate(plant);
    controller_api.terminate(controller);
    plant_api.free_instance(plant);
    controller_api.free_instance(controller);
    dlclose(master_library);
    dlclose(controller_library);
    dlclose(plant_library);
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("native master: 2 closed-loop runs of %d points and a refused controller step\n",
           POINTS);
    return 0;
}
