"""Write the fuzzers' seed corpora (fuzz/corpus/ for fuzz/fmi2_fuzzer.c,
fuzz/corpus3/ for fuzz/fmi3_fuzzer.c) in the byte code they interpret: a
handful of meaningful FMI 2.0 and FMI 3.0 sessions (co-simulation, model
exchange, FMU state and serialisation, bad values, lifecycle abuse, an
integrator failure, logging) from which libFuzzer mutates.
Run: .venv/bin/python fuzz/make_corpus.py"""
from __future__ import annotations

import math
import struct
from pathlib import Path
from xml.etree import ElementTree

(INSTANTIATE, FREE, SETUP, ENTER_INIT, EXIT_INIT, TERMINATE, RESET, SET_REAL, GET_REAL,
 INPUT_DER, OUTPUT_DER, DO_STEP, STATE, DESERIALIZE, DIRECTIONAL, ME, STATUS, LOGGING, OTHER,
 VERSION) = range(20)
# The value references in the order of the C table (fuzz_input.h's
# VALID_VRS), from the model description.
_XML = Path(__file__).resolve().parents[1] / "fmu" / "modelDescription.xml"
NAMES = {v.get("name"): int(v.get("valueReference"))
         for v in ElementTree.parse(_XML).getroot().iter("ScalarVariable")}
VALID = sorted(NAMES.values())
SLOT0, SLOT1, NULL = 0, 1, 2
NOT_NULL = 0  # any byte but 1 (or 7 for the FMU-state pointers)


def real(x: float) -> bytes:
    if isinstance(x, str):
        return bytes([{"-0": 1, "nan": 2, "inf": 3, "-inf": 4, "max": 5, "-max": 6, "min": 7,
                       "denormal": 8, "1e300": 9, "-1e300": 10, "1e-300": 13}[x]])
    if x == 0.0 and math.copysign(1.0, x) > 0:
        return bytes([0])
    scaled = round(x * 100)
    if abs(x * 100 - scaled) < 1e-9 and -32768 <= scaled < 32768:
        return bytes([14]) + struct.pack("<h", scaled)
    return bytes([12]) + struct.pack("<d", x)


def vr(name_or_number) -> bytes:
    v = NAMES[name_or_number] if isinstance(name_or_number, str) else name_or_number
    if v in VALID:
        return bytes([VALID.index(v)])
    if v == 0xFFFFFFFF:
        return bytes([0xF1])
    return bytes([0xF2]) + struct.pack("<I", v)


def instantiate(slot: int, cs: bool = True, name: str = "ok", guid: str = "ok",
                callbacks: str = "ok", logging: bool = False) -> bytes:
    how = (1 if cs else 0)
    how |= {"ok": 0, "empty": 0x02, "null": 0x04}[name]
    how |= {"ok": 0, "wrong": 0x08, "null": 0x10}[guid]
    how |= {"ok": 0, "no logger": 0x20, "no allocator": 0x40, "null": 0xE0}[callbacks]
    return bytes([INSTANTIATE, slot, how, 1, 0, int(logging)])


def setup(slot: int, start: float = 0.0, stop=None, tolerance=None) -> bytes:
    return (bytes([SETUP, slot, int(tolerance is not None), int(stop is not None)]) +
            real(start) + real(stop or 0.0) + real(tolerance or 0.0))


def op(code: int, slot: int) -> bytes:
    return bytes([code, slot])


def set_real(slot: int, values: dict, null_vr=False, null_values=False) -> bytes:
    out = bytes([SET_REAL, slot, len(values), 1 if null_vr else 0, 1 if null_values else 0])
    for k, v in values.items():
        out += (b"" if null_vr else vr(k)) + (b"" if null_values else real(v))
    return out


def get_real(slot: int, names) -> bytes:
    return bytes([GET_REAL, slot, len(names), 0, 0]) + b"".join(vr(n) for n in names)


def input_derivatives(slot: int, items, output=False) -> bytes:
    out = bytes([OUTPUT_DER if output else INPUT_DER, slot, len(items), 0, 0, 0])
    for name, order, value in items:
        out += vr(name) + bytes([order + 1]) + real(value)
    return out


def do_step(slot: int, step_tenths: int = 5, t=None, step=None) -> bytes:
    how = (3 if t is not None else 0) | (4 if step is not None else 0)
    out = bytes([DO_STEP, slot, how])
    if t is not None:
        out += real(t)
    out += real(step) if step is not None else bytes([step_tenths - 1])
    return out + bytes([1])


def state(slot: int, index: int, action: str, null=False, short=False) -> bytes:
    sub = {"get": 0, "set": 1, "free": 2, "serialize": 3}[action]
    out = bytes([STATE, slot, index, 0, sub, 7 if null else 0])
    if action == "serialize":
        out += bytes([3 if short else 0])
    return out


def deserialize_real(slot: int, index: int, flips=()) -> bytes:
    out = bytes([DESERIALIZE, slot, index, 1 | (len(flips) << 1)])
    for pos, xor in flips:
        out += struct.pack("<I", pos) + bytes([xor])
    return out


def deserialize_bytes(slot: int, index: int, data: bytes, near_real_size=False) -> bytes:
    n = len(data) - (170 if near_real_size else 0)
    assert 0 <= n < 256
    return bytes([DESERIALIZE, slot, index, 2 if near_real_size else 0, n]) + data


def directional(slot: int, unknowns, knowns, seeds) -> bytes:
    out = bytes([DIRECTIONAL, slot, len(unknowns), len(knowns), 0, 0, 0, 0])
    out += b"".join(vr(u) for u in unknowns)
    for k, s in zip(knowns, seeds):
        out += vr(k) + real(s)
    return out


def me(slot: int, action: str, x=(), arg=None, null=False) -> bytes:
    sub = ["enter event", "new discrete states", "enter continuous", "completed step",
           "set time", "set states", "get derivatives", "get indicators", "get states",
           "get nominals"].index(action)
    out = bytes([ME, slot, len(x), 1 if null else 0]) + b"".join(real(v) for v in x)
    out += bytes([sub])
    if action == "completed step":
        out += bytes([1])
    if action == "set time":
        out += real(arg)
    return out


def status(slot: int, kind: int, which: int, null=False) -> bytes:
    return bytes([STATUS, slot, kind, 1 if null else 0, which])


def logging(slot: int, names, on=True, null=False) -> bytes:
    table = ["logStatusError", "logStatusDiscard", "logStatusWarning", "logCalls",
             "logStatistics", "", "nope", None]
    return (bytes([LOGGING, slot, len(names), 1 if null else 0]) +
            bytes(table.index(n) for n in names) + bytes([int(on)]))


def other(slot: int, names, which: int) -> bytes:
    return bytes([OTHER, slot, len(names), 0]) + b"".join(vr(n) for n in names) + bytes([which])


def initialized(slot: int, cs=True, **start) -> bytes:
    return (instantiate(slot, cs) + setup(slot) + op(ENTER_INIT, slot) +
            (set_real(slot, start) if start else b"") + op(EXIT_INIT, slot))


STATES = ["u", "omega", "theta", "x", "y", "phi", "phi_dot"]

SEEDS = {
    "cs_session": (
        initialized(SLOT0, forcing_amplitude=2.0, u=0.1)
        + do_step(SLOT0) + do_step(SLOT0) + get_real(SLOT0, STATES + ["kinetic_energy"])
        + set_real(SLOT0, {"tau": 0.5}) + input_derivatives(SLOT0, [("tau", 1, 0.25), ("tau", 2, -0.1)])
        + do_step(SLOT0, 10)
        + input_derivatives(SLOT0, [("u", 1, 0.0), ("kinetic_energy", 1, 0.0)], output=True)
        + state(SLOT0, 0, "get") + state(SLOT0, 0, "serialize")
        + deserialize_real(SLOT0, 1) + state(SLOT0, 1, "set")
        + get_real(SLOT0, STATES) + op(TERMINATE, SLOT0) + op(RESET, SLOT0)
        + state(SLOT0, 0, "free") + op(FREE, SLOT0)),
    "me_session": (
        initialized(SLOT0, cs=False, forcing_amplitude=1.0)
        + me(SLOT0, "new discrete states") + me(SLOT0, "enter continuous")
        + me(SLOT0, "set time", arg=0.5) + me(SLOT0, "set states", x=[0.1] * 7)
        + me(SLOT0, "get derivatives", x=[0.0] * 7) + me(SLOT0, "get states", x=[0.0] * 7)
        + directional(SLOT0, ["der(u)", "der(omega)", "constraint_force"], ["u", "omega", "tau"],
                      [1.0, 0.5, 2.0])
        + me(SLOT0, "completed step") + me(SLOT0, "get nominals", x=[0.0] * 7)
        + me(SLOT0, "get indicators") + me(SLOT0, "enter event")
        + state(SLOT0, 2, "get") + state(SLOT0, 2, "set") + op(TERMINATE, SLOT0)),
    "bad_values": (
        initialized(SLOT0, forcing_amplitude=2.0)
        + set_real(SLOT0, {"tau": "nan"}) + set_real(SLOT0, {"tau": "inf", "u": 1.0})
        + set_real(SLOT0, {"m": 2.0}) + set_real(SLOT0, {0xFFFFFFFF: 1.0})
        + set_real(SLOT0, {"tau": 1.0}, null_values=True) + get_real(SLOT0, [17, 0xFFFFFFFF])
        + do_step(SLOT0, step=-1.0) + do_step(SLOT0, step="nan") + do_step(SLOT0, step="1e300")
        + do_step(SLOT0, t=3.0, step=1.0)
        + input_derivatives(SLOT0, [("tau", 3, 1.0)]) + input_derivatives(SLOT0, [("u", 1, 1.0)])
        + directional(SLOT0, ["m"], ["tau"], [1.0]) + directional(SLOT0, ["der(u)"], ["u"], ["nan"])
        + status(SLOT0, 0, 0, null=True) + status(SLOT0, 5, 1) + status(SLOT0, 2, 4)
        + status(SLOT0, 0, 5) + other(SLOT0, ["u"], 0) + other(SLOT0, ["u", "tau"], 5)
        + me(SLOT0, "set time", arg=1.0)),
    "bad_parameters": (
        instantiate(SLOT0) + setup(SLOT0, start="1e300", stop=1.0, tolerance=-1.0)
        + setup(SLOT0, start=0.0, tolerance="nan") + setup(SLOT0, start=5.0, stop=1.0)
        + setup(SLOT0, start="max") + op(ENTER_INIT, SLOT0)
        + set_real(SLOT0, {"I_r": 0.0, "b": -1.0, "rel_tol": "denormal", "abs_tol": 0.0})
        + op(EXIT_INIT, SLOT0) + set_real(SLOT0, {"I_r": 0.5, "b": 1.0, "rel_tol": "min"})
        + op(EXIT_INIT, SLOT0) + do_step(SLOT0) + do_step(SLOT0, step="min")),
    "lifecycle": (
        instantiate(SLOT0, guid="wrong") + instantiate(SLOT0, name="empty")
        + instantiate(SLOT0, name="null") + instantiate(SLOT0, callbacks="no allocator")
        + instantiate(SLOT0, callbacks="no logger") + instantiate(SLOT1, cs=False)
        + op(EXIT_INIT, SLOT0) + op(TERMINATE, SLOT0) + do_step(SLOT0) + op(FREE, SLOT0)
        + op(ENTER_INIT, NULL) + do_step(NULL) + get_real(NULL, ["u"]) + op(FREE, NULL)
        + initialized(SLOT0) + op(TERMINATE, SLOT0) + op(TERMINATE, SLOT0) + op(RESET, SLOT0)
        + op(RESET, SLOT0) + initialized(SLOT0) + op(FREE, SLOT1) + op(FREE, SLOT1)
        + bytes([VERSION, 0])),
    "discard": (
        initialized(SLOT0, omega=1e150, forcing_amplitude=1.0) + do_step(SLOT0, 10)
        + status(SLOT0, 0, 0) + status(SLOT0, 2, 1) + do_step(SLOT0)
        + get_real(SLOT0, STATES) + state(SLOT0, 0, "get") + op(TERMINATE, SLOT0)),
    "states_across_instances": (
        initialized(SLOT0, forcing_amplitude=2.0) + initialized(SLOT1, cs=False)
        + do_step(SLOT0) + state(SLOT0, 0, "get") + state(SLOT1, 0, "set")
        + state(SLOT0, 0, "serialize") + deserialize_real(SLOT1, 1)
        + deserialize_real(SLOT0, 2, flips=[(40, 0x10)]) + deserialize_real(SLOT0, 3, flips=[(12, 1)])
        + state(SLOT0, 0, "serialize", short=True) + state(SLOT0, 3, "set", null=True)
        + state(SLOT0, 3, "free", null=True) + state(SLOT1, 0, "free")
        + deserialize_bytes(SLOT0, 1, b"CSLG" + bytes(184), near_real_size=True)
        + deserialize_bytes(SLOT0, 1, b"garbage")),
    "large_times": (
        instantiate(SLOT0) + setup(SLOT0, start="1e300") + op(ENTER_INIT, SLOT0)
        + set_real(SLOT0, {"forcing_amplitude": 1.0}) + op(EXIT_INIT, SLOT0)
        + do_step(SLOT0, step="1e300") + do_step(SLOT0, step=1.0) + status(SLOT0, 2, 1)
        + get_real(SLOT0, STATES) + op(TERMINATE, SLOT0)),
    "step_end_overflow": (  # finding 1: t + h = inf (fixed; see tests/test_fuzz_findings.py)
        instantiate(SLOT0) + setup(SLOT0, start="max") + op(ENTER_INIT, SLOT0)
        + op(EXIT_INIT, SLOT0) + do_step(SLOT0, step="max") + do_step(SLOT0, step="1e300")
        + status(SLOT0, 0, 0) + op(TERMINATE, SLOT0)),
    "out_of_memory": (
        bytes([INSTANTIATE, SLOT0, 1, 0x30, 0, 0]) + bytes([INSTANTIATE, SLOT0, 1, 0x70, 0, 0])
        + setup(SLOT0) + op(ENTER_INIT, SLOT0) + op(EXIT_INIT, SLOT0)
        + state(SLOT0, 0, "get") + state(SLOT0, 0, "get") + state(SLOT0, 0, "serialize")
        + deserialize_real(SLOT0, 1) + bytes([DESERIALIZE, SLOT0, 2, 0x23, 0, 0, 0, 0, 0x41])),
    "logging": (
        instantiate(SLOT0, logging=True) + logging(SLOT0, ["logCalls", "logStatistics"])
        + logging(SLOT0, ["nope"]) + logging(SLOT0, [None]) + logging(SLOT0, [""])
        + logging(SLOT0, ["logStatusWarning"], null=True) + logging(SLOT0, [], on=False)
        + logging(SLOT0, [], on=True) + setup(SLOT0) + op(ENTER_INIT, SLOT0)
        + op(EXIT_INIT, SLOT0) + do_step(SLOT0) + op(TERMINATE, SLOT0)),
}


# ------------------------------------------------------------- FMI 3.0

(I3, FREE3, ENTER_INIT3, EXIT_INIT3, TERMINATE3, RESET3, SET3, GET3, OUTDER3, DO_STEP3, STATE3,
 DESER3, DERIV3, ME3, LOGGING3, OTHER3, UNSUPPORTED3) = range(17)


def vr3(name) -> bytes:
    return bytes([0x1F]) if name == "time" else bytes([0]) + vr(name)


def instantiate3(slot: int, kind: str = "CS", name="ok", token="ok", logger=True, extra=0) -> bytes:
    how = {"ok": 0, "empty": 0x02, "null": 0x04}[name] | {"ok": 0, "wrong": 0x08, "null": 0x10}[token]
    how |= 0 if logger else 0x20
    extra |= {"ME": 0, "CS": 1, "SE": 3}[kind]
    return bytes([I3, slot, how, extra, 0, 0])


def enter_init3(slot: int, start=0.0, stop=None, tolerance=None) -> bytes:
    return (bytes([ENTER_INIT3, slot, int(tolerance is not None), int(stop is not None)]) +
            real(start) + real(stop or 0.0) + real(tolerance or 0.0))


def set3(slot: int, values: dict, how: int = 0) -> bytes:
    return bytes([SET3, slot, len(values), how]) + b"".join(vr3(k) + real(v) for k, v in values.items())


def get3(slot: int, names, how: int = 0) -> bytes:
    return bytes([GET3, slot, len(names), how]) + b"".join(vr3(n) for n in names)


def do_step3(slot: int, step_tenths: int = 5, t=None, step=None, null=False) -> bytes:
    how = (3 if t is not None else 0) | (4 if step is not None else 0) | (0x38 if null else 0)
    out = bytes([DO_STEP3, slot, how])
    if t is not None:
        out += real(t)
    out += real(step) if step is not None else bytes([step_tenths - 1])
    return out + bytes([1])


def state3(slot: int, index: int, action: str, how: int = 0, short=False) -> bytes:
    sub = {"get": 0, "set": 1, "free": 2, "free the state itself": 3, "serialize": 4}[action]
    out = bytes([STATE3, slot, index, how, sub])
    return out + (bytes([3 if short else 0]) if action == "serialize" else b"")


def deserialize3(slot: int, index: int, flips=(), reseal=False) -> bytes:
    out = bytes([DESER3, slot, index, 1 | (len(flips) << 1) | (0x20 if reseal else 0)])
    for pos, xor in flips:
        out += struct.pack("<I", pos) + bytes([xor])
    return out


def derivatives3(slot: int, unknowns, knowns, seeds, adjoint=False, how=0) -> bytes:
    out = bytes([DERIV3, slot, len(unknowns), len(knowns), how | int(adjoint)])
    return (out + b"".join(vr3(u) for u in unknowns) + b"".join(vr3(k) for k in knowns) +
            b"".join(real(v) for v in seeds))


def me3(slot: int, action: str, x=(), arg=None, null=False) -> bytes:
    sub = ["enter event", "update discrete states", "enter continuous", "completed step",
           "set time", "set states", "get derivatives", "get indicators", "get states",
           "get nominals", "number of states", "number of indicators"].index(action)
    out = bytes([ME3, slot, len(x), 1 if null else 0]) + b"".join(real(v) for v in x) + bytes([sub])
    if action == "completed step":
        out += bytes([1])
    if action == "set time":
        out += real(arg)
    return out


def initialized3(slot: int, kind="CS", **start) -> bytes:
    out = instantiate3(slot, kind) + enter_init3(slot) + (set3(slot, start) if start else b"")
    out += bytes([EXIT_INIT3, slot])
    if kind == "ME":
        out += me3(slot, "update discrete states") + me3(slot, "enter continuous")
    return out


SEEDS3 = {
    "cs_session": (
        initialized3(SLOT0, forcing_amplitude=2.0, u=0.1) + do_step3(SLOT0) + do_step3(SLOT0)
        + get3(SLOT0, STATES + ["time", "kinetic_energy"]) + set3(SLOT0, {"tau": 0.5})
        + do_step3(SLOT0, 10) + bytes([OUTDER3, SLOT0, 2, 0]) + vr3("u") + bytes([2])
        + vr3("kinetic_energy") + bytes([2])
        + state3(SLOT0, 0, "get") + state3(SLOT0, 0, "serialize") + deserialize3(SLOT0, 1)
        + state3(SLOT0, 1, "set") + derivatives3(SLOT0, ["der(u)", "kinetic_energy"], ["u", "tau"],
                                                 [1.0, 0.5])
        + derivatives3(SLOT0, ["der(u)", "kinetic_energy"], ["u", "tau"], [1.0, 2.0], adjoint=True)
        + bytes([TERMINATE3, SLOT0, RESET3, SLOT0]) + state3(SLOT0, 0, "free") + bytes([FREE3, SLOT0])),
    "me_session": (
        initialized3(SLOT0, "ME", forcing_amplitude=1.0) + me3(SLOT0, "set time", arg=0.5)
        + me3(SLOT0, "set states", x=[0.1] * 7) + me3(SLOT0, "get derivatives", x=[0.0] * 7)
        + me3(SLOT0, "get states", x=[0.0] * 7) + me3(SLOT0, "completed step")
        + me3(SLOT0, "get nominals", x=[0.0] * 7) + me3(SLOT0, "get indicators")
        + me3(SLOT0, "number of states") + me3(SLOT0, "number of indicators")
        + me3(SLOT0, "enter event") + state3(SLOT0, 2, "get") + state3(SLOT0, 2, "set")
        + bytes([TERMINATE3, SLOT0])),
    "discard": (  # issue 11, item 2: the discard keeps the state, step mode goes on
        initialized3(SLOT0, forcing_amplitude=2.0) + do_step3(SLOT0, step="1e300")
        + do_step3(SLOT0) + initialized3(SLOT1, omega=1e150, forcing_amplitude=1.0)
        + do_step3(SLOT1, 10) + do_step3(SLOT1, 1) + get3(SLOT1, STATES)),
    "bad_values": (
        initialized3(SLOT0, forcing_amplitude=2.0) + set3(SLOT0, {"tau": "nan"})
        + set3(SLOT0, {"time": 1.0}) + set3(SLOT0, {"m": 2.0}) + set3(SLOT0, {"tau": 1.0}, how=0x0E)
        + get3(SLOT0, [17, 0xFFFFFFFF]) + do_step3(SLOT0, step=-1.0) + do_step3(SLOT0, null=True)
        + do_step3(SLOT0, t=3.0, step=1.0) + do_step3(SLOT0, t="max", step="max")
        + derivatives3(SLOT0, ["m"], ["tau"], [1.0]) + derivatives3(SLOT0, ["der(u)"], ["u"], ["nan"])
        + derivatives3(SLOT0, ["der(u)"], ["u"], [1.0], how=6)
        + bytes([OTHER3, SLOT0, 1, 0]) + vr3("u") + bytes([0])
        + bytes([OTHER3, SLOT0, 1, 8]) + vr3("u") + bytes([6]) + me3(SLOT0, "set time", arg=1.0)),
    "bad_parameters": (
        instantiate3(SLOT0) + enter_init3(SLOT0, start="1e300", stop=1.0, tolerance=-1.0)
        + enter_init3(SLOT0, start=5.0, stop=1.0) + enter_init3(SLOT0)
        + set3(SLOT0, {"I_r": 0.0, "b": -1.0, "rel_tol": "denormal"}) + bytes([EXIT_INIT3, SLOT0])
        + set3(SLOT0, {"I_r": 0.5, "b": 1.0}) + bytes([EXIT_INIT3, SLOT0]) + do_step3(SLOT0)),
    "lifecycle": (
        instantiate3(SLOT0, token="wrong") + instantiate3(SLOT0, name="empty")
        + instantiate3(SLOT0, "SE") + instantiate3(SLOT0, extra=0x30)
        + instantiate3(SLOT0, extra=0x90) + instantiate3(SLOT0, logger=False)
        + instantiate3(SLOT1, "ME") + bytes([EXIT_INIT3, SLOT0, TERMINATE3, SLOT0])
        + do_step3(SLOT0) + bytes([FREE3, SLOT0, FREE3, NULL]) + initialized3(SLOT0)
        + bytes([TERMINATE3, SLOT0, TERMINATE3, SLOT0, RESET3, SLOT0]) + initialized3(SLOT0)
        + bytes([FREE3, SLOT1, FREE3, SLOT1])),
    "states_across_instances": (
        initialized3(SLOT0, forcing_amplitude=2.0) + initialized3(SLOT1, "ME") + do_step3(SLOT0)
        + state3(SLOT0, 0, "get") + state3(SLOT1, 0, "set") + state3(SLOT0, 0, "free the state itself")
        + state3(SLOT1, 0, "get") + state3(SLOT0, 0, "serialize") + deserialize3(SLOT1, 1)
        + deserialize3(SLOT0, 2, flips=[(16, 0x20)], reseal=True)
        + deserialize3(SLOT0, 3, flips=[(12, 3)], reseal=True) + state3(SLOT0, 3, "free", how=9)
        + state3(SLOT0, 0, "free") + state3(SLOT0, 0, "set") + bytes([FREE3, SLOT0])),
    "unsupported": b"".join(bytes([UNSUPPORTED3, SLOT0, k]) + (vr3("u") if k >= 14 else b"")
                            + (real(0.0) if k == 16 else b"") for k in range(18))
                   + initialized3(SLOT0) + b"".join(bytes([UNSUPPORTED3, SLOT0, k]) for k in range(4)),
    "logging": (
        instantiate3(SLOT0) + bytes([LOGGING3, SLOT0, 2, 0, 3, 4, 1]) + bytes([LOGGING3, SLOT0, 1, 0, 6, 1])
        + bytes([LOGGING3, SLOT0, 1, 0, 7, 1]) + bytes([LOGGING3, SLOT0, 0, 0, 0])
        + enter_init3(SLOT0) + bytes([EXIT_INIT3, SLOT0]) + do_step3(SLOT0)),
}


def main() -> None:
    here = Path(__file__).resolve().parent
    for folder, seeds in (("corpus", SEEDS), ("corpus3", SEEDS3)):
        out = here / folder
        out.mkdir(exist_ok=True)
        for name, data in seeds.items():
            (out / f"seed_{name}").write_bytes(data)
        print(f"wrote {len(seeds)} seeds to {out}")


if __name__ == "__main__":
    main()
