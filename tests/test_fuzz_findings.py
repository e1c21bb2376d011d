"""Regression tests for what fuzzing the FMU found (fuzz/fmi2_fuzzer.c,
./build.sh fuzz), for both the FMI 2.0 and the FMI 3.0 glue.

1. A step whose end time overflows: t + h = inf for finite t and h (e.g.
   t = 1e308, h = 1e308).  The glue passed t_end = inf to the integrator,
   which refused it as a bad argument; the glue reported that as an
   integrator failure, fmi2Discard, and the instance was then stuck in
   "step failed".  Now it is refused up front with fmi2Error and a message,
   and nothing changes: the next valid step works.
"""
from __future__ import annotations

from ctypes import byref, c_bool, c_double, c_int

import numpy as np

from helpers.fmu_host import ERROR, OK, VR, make_host, status_of
from helpers.fmi3_host import make_host3, robustness


def test_fmi2_step_ending_past_dbl_max_is_refused(unzipped, model_description):
    host = make_host(unzipped, model_description, start={"forcing_amplitude": 2.0},
                     start_time=1e308)
    try:
        before = host.states()
        host.clear_log()
        assert status_of(lambda: host.fmu.doStep(1e308, 1e308)) == ERROR
        assert len(host.log) == 1 and "ends past the largest double" in host.log[0].message
        r = host.log[0]
        print(f"ROBUSTNESS | fmi2DoStep t + h overflows (t = 1e308, h = 1e308) | {r.status} | "
              f"{r.category} | {r.message}")
        assert np.array_equal(host.states(), before)
        # Still "step complete", not "step failed": fmi2GetStatus says OK.
        value = c_int(-1)
        assert host.fmu.fmi2GetStatus(host.c, 0, byref(value)) == OK and value.value == OK
    finally:
        host.free()


def test_fmi3_step_ending_past_dbl_max_is_refused(unzipped3, md3):  # noqa: F811
    host = make_host3(unzipped3, md3, start={"forcing_amplitude": 2.0}, start_time=1e308)
    try:
        before = host.states()
        flags = [c_bool() for _ in range(3)]
        last = c_double()
        host.log.clear()
        status = host.raw("fmi3DoStep", c_double(1e308), c_double(1e308), c_bool(True),
                          *map(byref, flags), byref(last))
        assert status == ERROR
        assert len(host.errors()) == 1 and "ends past the largest double" in host.errors()[0]
        robustness("fmi3DoStep t + h overflows (t = 1e308, h = 1e308)", host.log[0])
        assert np.array_equal(host.states(), before)
        assert host.fmu.getFloat64([VR["tau"]]) == [0.0]
    finally:
        host.fmu.freeInstance()
