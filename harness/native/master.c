/* The native master of the harness (issue 13): the whole Gauss-Seidel closed loop of two
 * FMI 2.0 co-simulation instances, a plant and a controller, over a communication grid in
 * one call.  Built by ./build.sh into harness/data/ (package data); called once per run
 * from harness/native/master.py through ctypes with the two instances' FMI function
 * pointers (resolved from the libraries fmpy loaded) and component pointers.
 *
 * At each communication point t_k (the exchange order of harness/system/masters.py's
 * Gauss-Seidel master, call for call):
 *   record: the plant's recorded outputs into row k of the caller's array (row-major,
 *   count x n), before tau is set, as harness/simulation/loop.py reads them (an output
 *   with feedthrough from tau, the constraint force, is the one seen by the Python loop)
 *   controller.theta <- plant.theta, controller.omega <- plant.omega   (fmi2GetReal/SetReal)
 *   plant.tau <- controller.tau, with fmi2GetRealOutputDerivatives (orders 1, 2) handed to
 *   fmi2SetRealInputDerivatives when `derivatives` is non-zero
 *   record: the controller's recorded outputs into row k of its array
 *   if k < count - 1: fmi2DoStep(plant, t_k, h_k), fmi2DoStep(controller, t_k, h_k),
 *   h_k = t_{k+1} - t_k.
 * The first call returning fmi2Discard or worse stops the loop: the status, which
 * instance, which call, the point index and its time go into *failure and the status is
 * returned (the FMU's own message went to its logger, i.e. to the harness).
 */
#include "master.h"

enum { PLANT = 0, CONTROLLER = 1 };

SLEIGH_MASTER_EXPORT int sleigh_master_abi(void) { return SLEIGH_MASTER_ABI; }

static int failed(SleighMasterFailure *failure, fmi2Status status, int instance, int call,
                  size_t point, double time) {
    if (failure != NULL) {
        failure->status = (int)status;
        failure->instance = instance;
        failure->call = call;
        failure->point = point;
        failure->time = time;
    }
    return (int)status;
}

#define CHECK(expression, instance, call)                                        \
    do {                                                                         \
        fmi2Status status_ = (expression);                                       \
        if (status_ >= fmi2Discard) return failed(failure, status_, instance, call, k, t); \
    } while (0)

/* The closed loop over grid[0 .. count - 1]; returns fmi2OK (0) or the failing status. */
SLEIGH_MASTER_EXPORT int sleigh_master_run(
    const SleighMasterApi *plant_api, fmi2Component plant,
    const SleighMasterApi *controller_api, fmi2Component controller,
    const SleighMasterLinks *links, int derivatives, const double *grid, size_t count,
    const fmi2ValueReference *plant_recorded, size_t plant_width, double *plant_record,
    const fmi2ValueReference *controller_recorded, size_t controller_width,
    double *controller_record, SleighMasterFailure *failure) {
    const fmi2Integer orders[2] = {1, 2};
    const fmi2ValueReference tau_twice[2] = {links->controller_tau, links->controller_tau};
    const fmi2ValueReference plant_tau_twice[2] = {links->plant_tau, links->plant_tau};
    fmi2Real value, rates[2];
    size_t k;
    double t = count > 0 ? grid[0] : 0.0;

    if (failure != NULL) {
        failure->status = (int)fmi2OK;
        failure->instance = -1;
        failure->call = -1;
        failure->point = 0;
        failure->time = t;
    }
    for (k = 0; k < count; ++k) {
        t = grid[k];
        if (plant_width > 0) {
            CHECK(plant_api->get_real(plant, plant_recorded, plant_width,
                                      plant_record + k * plant_width), PLANT, CALL_GET_REAL);
        }
        CHECK(plant_api->get_real(plant, &links->plant_theta, 1, &value), PLANT, CALL_GET_REAL);
        CHECK(controller_api->set_real(controller, &links->controller_theta, 1, &value),
              CONTROLLER, CALL_SET_REAL);
        CHECK(plant_api->get_real(plant, &links->plant_omega, 1, &value), PLANT, CALL_GET_REAL);
        CHECK(controller_api->set_real(controller, &links->controller_omega, 1, &value),
              CONTROLLER, CALL_SET_REAL);
        CHECK(controller_api->get_real(controller, &links->controller_tau, 1, &value),
              CONTROLLER, CALL_GET_REAL);
        if (derivatives) {
            CHECK(controller_api->get_output_derivatives(controller, tau_twice, 2, orders, rates),
                  CONTROLLER, CALL_GET_OUTPUT_DERIVATIVES);
        }
        CHECK(plant_api->set_real(plant, &links->plant_tau, 1, &value), PLANT, CALL_SET_REAL);
        if (derivatives) {
            CHECK(plant_api->set_input_derivatives(plant, plant_tau_twice, 2, orders, rates),
                  PLANT, CALL_SET_INPUT_DERIVATIVES);
        }
        if (controller_width > 0) {
            CHECK(controller_api->get_real(controller, controller_recorded, controller_width,
                                           controller_record + k * controller_width),
                  CONTROLLER, CALL_GET_REAL);
        }
        if (k + 1 < count) {
            double h = grid[k + 1] - t;
            CHECK(plant_api->do_step(plant, t, h, fmi2True), PLANT, CALL_DO_STEP);
            CHECK(controller_api->do_step(controller, t, h, fmi2True), CONTROLLER, CALL_DO_STEP);
        }
    }
    return (int)fmi2OK;
}
