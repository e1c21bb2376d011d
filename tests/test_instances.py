"""Independence of instances: the FMU keeps no mutable global, so instances
interleaved call by call, of either interface, give bit-identical results to
each one run alone, and one instance's errors go to its own logger only."""
from __future__ import annotations

import numpy as np

from helpers.fmu_host import ERROR, VR, make_host, status_of

OUTPUTS = list(range(17))
CS_PARAMETERS = [
    {"forcing_amplitude": 2.0},
    {"forcing_amplitude": 1.5, "forcing_frequency": 2.0, "c": 0.3, "m": 1.4},
    {"forcing_amplitude": 0.7, "forcing_phase": 1.0, "b": 0.4, "I": 0.2, "u": 0.5, "theta": 1.0},
]
ME_PARAMETERS = [
    {"forcing_amplitude": 2.0, "omega": 0.3},
    {"forcing_amplitude": 1.0, "forcing_frequency": 3.0, "I_r": 0.2, "x": 1.0},
]


class CsRun:
    """One co-simulation instance advanced one step per call, with its own
    irregular steps and an external torque with a rate."""

    def __init__(self, unzipped, md, start, seed):
        self.host = make_host(unzipped, md, start=start)
        self.rng = np.random.default_rng(seed)
        self.t = 0.0
        self.out = []

    def step(self):
        h = float(self.rng.uniform(0.01, 0.3))
        self.host.fmu.setReal([VR["tau"]], [0.2 * np.cos(self.t)])
        self.host.fmu.setRealInputDerivatives([VR["tau"]], [1], [-0.2 * np.sin(self.t)])
        self.host.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h
        self.out.append(self.host.fmu.getReal(OUTPUTS))

    def result(self):
        return np.array(self.out).tobytes()


class MeRun:
    """One model-exchange instance integrated by classical RK4 (h = 0.02),
    one RK4 step per call; each stage is a separate round of FMI calls."""

    def __init__(self, unzipped, md, start):
        self.host = make_host(unzipped, md, "ME", start=start)
        self.host.fmu.enterEventMode()
        self.host.fmu.newDiscreteStates()
        self.host.fmu.enterContinuousTimeMode()
        self.x = np.array(self.host.fmu.getReal(list(range(1, 8))))
        self.t = 0.0
        self.out = []

    def f(self, t, x):
        self.host.fmu.setTime(t)
        self.host.fmu.setContinuousStates(np.ctypeslib.as_ctypes(np.array(x)), 7)
        dx = np.zeros(7)
        self.host.fmu.getDerivatives(np.ctypeslib.as_ctypes(dx), 7)
        return dx

    def step(self, h=0.02):
        t, x = self.t, self.x
        k1 = self.f(t, x)
        k2 = self.f(t + h / 2, x + h / 2 * k1)
        k3 = self.f(t + h / 2, x + h / 2 * k2)
        k4 = self.f(t + h, x + h * k3)
        self.x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        self.t = t + h
        self.f(self.t, self.x)
        self.host.fmu.completedIntegratorStep()
        self.out.append(self.host.fmu.getReal(OUTPUTS))

    def result(self):
        return np.array(self.out).tobytes()


def _alone(make, n):
    run = make()
    try:
        for _ in range(n):
            run.step()
        return run.result()
    finally:
        run.host.free()


def test_two_cs_instances_interleaved_step_by_step(unzipped, model_description):
    md = model_description
    a = CsRun(unzipped, md, CS_PARAMETERS[0], seed=1)
    b = CsRun(unzipped, md, CS_PARAMETERS[1], seed=2)
    try:
        for _ in range(100):
            a.step()
            b.step()
        together = a.result(), b.result()
    finally:
        a.host.free()
        b.host.free()
    assert together[0] == _alone(lambda: CsRun(unzipped, md, CS_PARAMETERS[0], seed=1), 100)
    assert together[1] == _alone(lambda: CsRun(unzipped, md, CS_PARAMETERS[1], seed=2), 100)
    assert together[0] != together[1]


def test_cs_and_me_instances_alive_at_once(unzipped, model_description):
    """Three CS and two ME instances advanced in turn, the second CS freed
    half-way: each agrees bit for bit with its lone run."""
    md = model_description
    makers = ([lambda p=p, k=k: CsRun(unzipped, md, p, seed=10 + k) for k, p in enumerate(CS_PARAMETERS)]
              + [lambda p=p: MeRun(unzipped, md, p) for p in ME_PARAMETERS])
    runs = [make() for make in makers]
    freed = {}
    try:
        for n in range(60):
            for k, run in enumerate(runs):
                if k in freed:
                    continue
                run.step()
            if n == 29:
                freed[1] = runs[1].result()
                runs[1].host.free()
        results = [freed.get(k) or run.result() for k, run in enumerate(runs)]
    finally:
        for k, run in enumerate(runs):
            if k not in freed:
                run.host.free()
    for k, make in enumerate(makers):
        assert results[k] == _alone(make, 30 if k == 1 else 60), k
    assert len(set(results)) == len(results)


def test_errors_go_to_the_logger_of_the_instance_that_made_them(unzipped, model_description):
    a = make_host(unzipped, model_description, start={"forcing_amplitude": 2.0})
    b = make_host(unzipped, model_description, start={"forcing_amplitude": 2.0})
    try:
        assert status_of(lambda: a.fmu.getReal([99])) == ERROR
        assert status_of(lambda: b.fmu.doStep(currentCommunicationPoint=5.0, communicationStepSize=0.1)) == ERROR
        assert [r.message for r in a.log] == ["fmi2GetReal: no Real variable has value reference 99"]
        assert len(b.log) == 1 and "currentCommunicationPoint 5" in b.log[0].message
        # a's failure did not touch b, nor b's a
        a.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
        b.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
        assert np.array_equal(a.states(), b.states())
    finally:
        a.free()
        b.free()


def test_many_instances_created_and_freed_in_any_order(unzipped, model_description):
    rng = np.random.default_rng(3)
    hosts = {}
    for k in range(40):
        hosts[k] = make_host(unzipped, model_description, "CS" if k % 3 else "ME",
                             start={"forcing_amplitude": float(k)})
    order = rng.permutation(40)
    for k in order[:20]:
        hosts.pop(int(k)).free()
    for k, host in hosts.items():
        assert host.get("forcing_amplitude")[0] == float(k)
        if k % 3:
            host.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.5)
        assert host.errors() == []
    for host in hosts.values():
        host.free()
