"""Every declared min and max is what the FMU accepts: for each variable of each FMU
(plant and controller, FMI 2.0 and 3.0) with a min or a max (its own or its declared
type's), exactly min and max are accepted and the next value beyond (the next double,
math.nextafter; the next integer) is refused with Error and one message naming the
variable.  Before: the controller declared forcing_frequency min="0" and refused 0, the
plant declared m, I_r and rel_tol min="0" and refused 0.

The plant's forcing_frequency has no bound: Omega = 0 is its constant torque A sin(phase),
the same run as that torque on tau.  The analysis commands still need Omega > 0."""
from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest

from helpers.fmu_host import VR, make_host, record_steps
from helpers.parameter_probe import ERROR, OK, model, probe
from helpers.paths import CONTROLLER_FMU3_PATH, CONTROLLER_FMU_PATH, FMU3_PATH, FMU_PATH, ROOT

FMUS = {"plant-fmi2": FMU_PATH, "plant-fmi3": FMU3_PATH, "controller-fmi2": CONTROLLER_FMU_PATH,
        "controller-fmi3": CONTROLLER_FMU3_PATH}


def _bound(variable, which: str):
    own = getattr(variable, which)
    return own if own is not None else getattr(variable.declaredType, which, None)


def _cases():
    """(fmu label, variable, value, side, accepted) for every declared bound."""
    cases = []
    for label, path in FMUS.items():
        md, _ = model(path)
        for v in md.modelVariables:
            integer = v.type in ("Integer", "Int32")
            for which, direction in (("min", -1), ("max", +1)):
                text = _bound(v, which)
                if text is None:
                    continue
                bound = int(text) if integer else float(text)
                beyond = bound + direction if integer else math.nextafter(bound, direction * math.inf)
                cases.append((label, v.name, bound, which, True))
                cases.append((label, v.name, beyond, which, False))
    return cases


CASES = _cases()


def test_the_bounds_under_test():
    """Seven bounded parameters in each plant and the sensitivities switch (nine bounds: the
    switch has a min and a max), sixteen in each controller (twenty bounds: law, seed,
    schedule_count and waypoint_count have a min and a max) in each controller."""
    per_fmu = {label: {(name, which) for (l, name, _, which, _) in CASES if l == label}
               for label in FMUS}
    assert {len(bounds) for label, bounds in per_fmu.items() if "plant" in label} == {9}
    assert {len(bounds) for label, bounds in per_fmu.items() if "controller" in label} == {20}
    assert ("forcing_frequency", "min") in per_fmu["controller-fmi3"]


@pytest.mark.parametrize("label, name, value, which, accepted", CASES,
                         ids=[f"{c[0]}-{c[1]}={c[2]!r}" for c in CASES])
def test_a_declared_bound_is_accepted_and_the_next_value_beyond_refused(label, name, value, which,
                                                                         accepted):
    outcome = probe(FMUS[label], name, value)
    if accepted:
        assert outcome.status == OK and outcome.log == (), (label, name, value, outcome)
        return
    assert outcome.status == ERROR, (label, name, value, outcome)
    errors = [entry for entry in outcome.log if entry[0] >= ERROR]
    assert len(errors) == 1 and name in errors[0][2], (label, name, value, outcome.log)
    status, category, message = errors[0]
    prefix = "SleighController " if label.startswith("controller") else ""
    side = "below min" if which == "min" else "above max"
    print(f"ROBUSTNESS | {prefix}{outcome.function} with {name} = {value!r} ({side}) | {status} | "
          f"{category} | {message}")


def test_forcing_frequency_zero_is_the_plants_constant_torque(unzipped, model_description):
    """A sin(0 t + phase) = A sin(phase): the run equals that torque on tau, bit for bit."""
    amplitude, phase = 0.7, 1.1
    constant = amplitude * math.sin(phase)
    runs = []
    for start, tau in (({"forcing_amplitude": amplitude, "forcing_frequency": 0.0,
                         "forcing_phase": phase}, 0.0),
                       ({}, constant)):
        host = make_host(unzipped, model_description, initialize=False)
        try:
            host.fmu.setupExperiment(startTime=0.0)
            host.fmu.enterInitializationMode()
            if start:
                host.fmu.setReal([VR[k] for k in start], list(start.values()))
            host.fmu.exitInitializationMode()
            _, states = record_steps(host, 20.0, 0.1,
                                     lambda t, h=host, tau=tau: h.fmu.setReal([VR["tau"]], [tau]))
            runs.append(states)
        finally:
            host.free()
    with_forcing, with_tau = runs
    assert np.array_equal(with_forcing, with_tau)
    assert np.max(np.abs(with_forcing)) > 0.1  # the torque moved the sleigh


@pytest.mark.parametrize("command", [
    ["hb", "--amplitude", "1", "--omega", "0"],
    ["limit-cycle", "--amplitude", "1", "--omega", "0"],
    ["feedforward", "--vnet", "0.2", "--omega", "0"],
    ["closed-paths", "--omega", "0"],
    ["sweep", "--amplitude", "1", "--omega", "0,1", "--out", "never-written"],
    ["paths", "--omega", "0", "--amplitude", "1", "--out", "never-written"],
], ids=["hb", "limit-cycle", "feedforward", "closed-paths", "sweep", "paths"])
def test_the_analysis_commands_still_refuse_forcing_frequency_zero(command, tmp_path):
    """Their period is T = 2 pi / Omega: one line naming --omega and the value, exit 2."""
    run = subprocess.run([str(ROOT / ".venv" / "bin" / "sleigh"), *command], capture_output=True,
                         text=True, timeout=120, cwd=tmp_path)
    assert run.returncode == 2, (run.returncode, run.stdout[-500:], run.stderr[-2000:])
    assert "Traceback" not in run.stderr and not (tmp_path / "never-written").exists()
    last = run.stderr.strip().splitlines()[-1]
    assert "omega" in last and "> 0" in last and "got 0.0" in last, run.stderr
