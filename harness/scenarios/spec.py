"""Scenario files: parsing and validation of the TOML format of issue 10 (stdlib ``tomllib``).

A scenario file (SI units; see ``docs/scenarios.md`` and ``scenarios/*.toml``)::

    [scenario]     name, duration [s], step [s] (0.05), fmu (optional, relative to the file)
    [plant]        m [kg], I [kg m^2], I_r [kg m^2], b [m], c [N s/m]   (the true plant)
    [model]        the same keys: what the feedforward designs with (default: [plant])
    [forcing]      omega [rad/s] (1), vnet [m/s] | amplitude [N m] (exactly one),
                   harmonics (K >= 1 or "exact"), speed_gain [N m/(m/s)] (0),
                   speed_start [s] (0: the speed loop acts from the first period boundary)
    [heading]      law ("integral" | "pd" | "none" | "package.module:Class", the module
                   looked for beside the file first: law_class),
                   ki, kp, kd, torque_limit [N m] (inf), reference [[t, theta], ...] |
                   waypoints [[x, y], ...], acceptance_radius [m] (1), options (a table:
                   keyword arguments of a "module:Class" law)
    [plan]         start [x, y, heading], goal [x, y, heading], obstacles [[x, y, r], ...],
                   clearance [m] (0), planner ("dubins" | "rrtstar"; "rrtstar" with
                   obstacles), time_limit [s] (10), seed (1), iterations (500),
                   turning_radius [m] (the minimum the torque limit allows), lookahead [m]
                   (5), curvature_feedforward (true); planned, then followed by law = "pd"
    [disturbance]  torque_noise [N m] (0), seed (0)
    [path]         type ("line" | "circle" | "polyline" | "spline"), points [[x, y], ...]
                   (line: 2, polyline >= 2, spline >= 3; closed when the last repeats the
                   first), center [x, y], radius [m], direction ("ccw" | "cw") (circle),
                   lookahead [m] (5), curvature_feedforward (true), speed [m/s, ...] (one
                   per segment: amplitude scheduling); followed by heading.law = "pd"
    [regression]   reference (CSV, relative to the file), interval [s] (1), abs, rel (band)

Every problem is a :class:`~harness.errors.ScenarioError` whose one line names the file, the
key and the problem, e.g. ``square.toml: forcing.omgea: unknown key (did you mean omega?)``.

Why this module is long: it is the one reader of the format -- every table, its keys, their
types and ranges, and the checks of what a file may name (scenario names that become file
names, the regression reference that must stay in the file's folder, the caps on schedules
and samples) -- so that a rule is checked in one place before anything runs or is written.
"""
from __future__ import annotations

import ast
import difflib
import importlib
import importlib.machinery
import math
import re
import sys
import tomllib
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from .. import defaults
from ..errors import INTERRUPTS, ScenarioError
from ..fileio import temporary_name_bytes
from ..parameters import FMU_NAMES, POSITIVE_FIELDS, SleighParameters

__all__ = ["Scenario", "ForcingSettings", "HeadingSettings", "RegressionSettings", "PathSettings",
           "PlanSettings", "load_scenario", "parse_scenario", "shown_path", "law_class", "LAWS",
           "OUTPUT_SUFFIXES", "ANIMATION_SUFFIX"]

#: What ``sleigh run`` writes per scenario NAME: NAME.csv, NAME.png, NAME.json.
OUTPUT_SUFFIXES = (".csv", ".png", ".json")
#: What ``sleigh run --animate`` writes besides: NAME.gif.
ANIMATION_SUFFIX = ".gif"
#: The built-in heading laws (anything else must be "package.module:Class").
LAWS = ("integral", "pd", "none")
_PARAMETER_KEYS = {key: attribute for attribute, key in FMU_NAMES.items()}  # m -> mass, ...
_KEYS: dict[str, tuple[str, ...]] = {
    "scenario": ("name", "duration", "step", "fmu"),
    "plant": tuple(_PARAMETER_KEYS),
    "model": tuple(_PARAMETER_KEYS),
    "forcing": ("omega", "vnet", "amplitude", "harmonics", "speed_gain", "speed_start"),
    "heading": ("law", "ki", "kp", "kd", "torque_limit", "reference", "waypoints",
                "acceptance_radius", "options"),
    "plan": ("start", "goal", "obstacles", "clearance", "planner", "time_limit", "seed",
             "iterations", "turning_radius", "lookahead", "curvature_feedforward"),
    "disturbance": ("torque_noise", "seed"),
    "regression": ("reference", "interval", "abs", "rel"),
    "path": ("type", "points", "center", "radius", "direction", "lookahead",
             "curvature_feedforward", "speed"),
}
#: The path types of a [path] table.
PATH_TYPES = ("line", "circle", "polyline", "spline")
#: Default line-of-sight lookahead [m].
DEFAULT_LOOKAHEAD = 5.0


@dataclass(frozen=True)
class ForcingSettings:
    """omega [rad/s]; vnet [m/s] or amplitude [N m] (one is None); harmonics (int or
    "exact"); speed_gain [N m/(m/s)]; speed_start [s]."""

    omega: float
    vnet: float | None
    amplitude: float | None
    harmonics: int | str
    speed_gain: float
    speed_start: float


@dataclass(frozen=True)
class HeadingSettings:
    """law; gains ki [N m/(rad s)], kp [N m/rad], kd [N m s/rad]; torque_limit [N m];
    reference ((t [s], theta [rad]), ...) or waypoints ((x, y) [m], ...); acceptance_radius
    [m]; options (keyword arguments of a custom law)."""

    law: str
    ki: float
    kp: float
    kd: float
    torque_limit: float
    reference: tuple[tuple[float, float], ...] | None
    waypoints: tuple[tuple[float, float], ...] | None
    acceptance_radius: float
    options: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RegressionSettings:
    """reference CSV path (absolute), resampling interval [s], band (abs, rel)."""

    reference: Path
    interval: float
    abs: float
    rel: float


@dataclass(frozen=True)
class PathSettings:
    """A [path] table: the reference path (a :class:`~harness.motion.ReferencePath`),
    lookahead [m], curvature_feedforward, and speed (m/s per segment, or None)."""

    type: str
    path: Any
    lookahead: float
    curvature_feedforward: bool
    speed: tuple[float, ...] | None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario file."""

    path: Path
    name: str
    duration: float
    step: float
    fmu: Path | None
    plant: SleighParameters
    model: SleighParameters
    forcing: ForcingSettings
    heading: HeadingSettings
    torque_noise: float
    seed: int
    regression: RegressionSettings | None
    reference_path: PathSettings | None = None
    plan: "PlanSettings | None" = None

    @property
    def file(self) -> str:
        """The scenario file's path as messages show it (:func:`shown_path`)."""
        return shown_path(self.path)

    @property
    def period(self) -> float:
        """T = 2 pi / Omega [s]."""
        return 2.0 * math.pi / self.forcing.omega


def shown_path(path: str | Path) -> str:
    """``path`` for a one-line message: characters that are not printable (a newline, an
    escape) shown as Python escapes."""
    text = str(path)
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


class _Reader:
    """Typed access to one section, every error naming file and key."""

    def __init__(self, file: str, section: str, table: Mapping[str, Any]) -> None:
        self.file, self.section, self.table = file, section, table

    def fail(self, key: str, problem: str) -> ScenarioError:
        return ScenarioError(f"{self.file}: {self.section}.{key}: {problem}")

    def has(self, key: str) -> bool:
        return key in self.table

    def number(self, key: str, default: float | None = None, *, minimum: float | None = None,
               strictly: bool = False, allow_inf: bool = False) -> float:
        if key not in self.table:
            if default is None:
                raise self.fail(key, "missing (required)")
            return default
        value = self.table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(key, f"must be a number, got {_show(value)}")
        number = float(value)
        if math.isnan(number) or (math.isinf(number) and not allow_inf):
            raise self.fail(key, f"must be a finite number, got {value!r}")
        if minimum is not None and (number < minimum or (strictly and number == minimum)):
            raise self.fail(key, f"must be {'>' if strictly else '>='} {minimum:g}, got {value!r}")
        return number

    def integer(self, key: str, default: int, minimum: int = 0,
                maximum: int | None = None) -> int:
        value = self.table.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"must be an integer, got {_show(value)}")
        if value < minimum:
            raise self.fail(key, f"must be >= {minimum}, got {value!r}")
        if maximum is not None and value > maximum:
            raise self.fail(key, f"must be <= {maximum}, got {value!r}")
        return value

    def string(self, key: str, default: str | None = None) -> str | None:
        if key not in self.table:
            return default
        value = self.table[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, f"must be a non-empty string, got {_show(value)}")
        return value

    def pairs(self, key: str) -> tuple[tuple[float, float], ...] | None:
        if key not in self.table:
            return None
        value = self.table[key]
        if not isinstance(value, list) or not value:
            raise self.fail(key, f"must be a non-empty array of [a, b] pairs, got {_show(value)}")
        if len(value) > defaults.MAX_SCHEDULE_POINTS:
            raise self.fail(key, f"has {len(value)} entries, more than the cap "
                                 f"{defaults.MAX_SCHEDULE_POINTS}")
        pairs = []
        for i, item in enumerate(value):
            if (not isinstance(item, list) or len(item) != 2
                    or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in item)):
                raise self.fail(key, f"entry {i} must be a pair of numbers, got {_show(item)}")
            if not all(math.isfinite(v) for v in item):
                raise self.fail(key, f"entry {i} must be finite numbers, got {item!r}")
            pairs.append((float(item[0]), float(item[1])))
        return tuple(pairs)


def _show(value: object) -> str:
    if isinstance(value, (dict, list)):
        return f"{'a table' if isinstance(value, dict) else 'an array'} ({value!r})"[:80]
    return f"{type(value).__name__} {value!r}"[:80]


def _closest(word: str, options) -> str:
    match = difflib.get_close_matches(word, list(options), n=1, cutoff=0.0)
    return f" (did you mean {match[0]}?)" if match else ""


def _check_keys(file: str, document: Mapping[str, Any]) -> None:
    for section, table in document.items():
        if section not in _KEYS:
            raise ScenarioError(f"{file}: [{section}]: unknown section{_closest(section, _KEYS)}")
        if not isinstance(table, dict):
            raise ScenarioError(f"{file}: {section}: must be a table [{section}], got {_show(table)}")
        for key in table:
            if key not in _KEYS[section]:
                raise ScenarioError(f"{file}: {section}.{key}: unknown key"
                                    f"{_closest(key, _KEYS[section])}")


def _parameters(reader: _Reader, base: SleighParameters) -> SleighParameters:
    values = {}
    for key, attribute in _PARAMETER_KEYS.items():
        strictly = attribute in POSITIVE_FIELDS   # the C model's rules (m, I_r > 0)
        values[attribute] = reader.number(key, getattr(base, attribute), minimum=0.0,
                                          strictly=strictly)
    return SleighParameters(**values)


def _forcing(reader: _Reader) -> ForcingSettings:
    # The controller's rule for forcing_frequency (fmu/src/controller/controller_parameters.h).
    omega = reader.number("omega", defaults.FORCING_FREQUENCY,
                          minimum=defaults.MIN_FORCING_FREQUENCY)
    has_vnet, has_amplitude = reader.has("vnet"), reader.has("amplitude")
    if has_vnet and has_amplitude:
        raise reader.fail("vnet", "give exactly one of vnet and amplitude, not both")
    if not (has_vnet or has_amplitude):
        raise reader.fail("vnet", "missing: give exactly one of vnet (m/s) and amplitude (N m)")
    vnet = reader.number("vnet", minimum=0.0, strictly=True) if has_vnet else None
    amplitude = reader.number("amplitude") if has_amplitude else None
    harmonics: int | str = defaults.HARMONICS
    if reader.has("harmonics"):
        value = reader.table["harmonics"]
        if value == "exact":
            harmonics = "exact"
        elif isinstance(value, int) and not isinstance(value, bool) and value >= 1:
            harmonics = value
        else:
            raise reader.fail("harmonics", f'must be an integer >= 1 or "exact", got {_show(value)}')
    gain = reader.number("speed_gain", 0.0, minimum=0.0)
    if gain > 0.0 and vnet is None:
        raise reader.fail("speed_gain", "needs vnet (the speed the loop holds), not amplitude")
    return ForcingSettings(omega, vnet, amplitude, harmonics, gain,
                           reader.number("speed_start", 0.0, minimum=0.0))


#: Scenario folder -> the names of the modules imported from it (see law_class).
_FOLDER_MODULES: dict[Path, set[str]] = {}


def _beside(folder: Path, top: str) -> Path | None:
    """``folder/top/__init__.py`` or ``folder/top.py``, if either is a file."""
    for candidate in (folder / top / "__init__.py", folder / f"{top}.py"):
        if candidate.is_file():
            return candidate.resolve()
    return None


def _same_folder(entry: str, folder: Path) -> bool:
    try:
        return Path(entry or ".").resolve() == folder
    except (OSError, RuntimeError, ValueError):
        return False


def _import_law_module(module_name: str, folder: Path):
    """The module of a ``"module:Class"`` law, the scenario's ``folder`` searched first.

    If the folder holds the law's top-level module (``mylaw.py`` or ``mylaw/``), that is
    what is imported (the folder is on ``sys.path`` during the import only, so its
    siblings import too), whatever the working folder and ``PYTHONPATH``.  So that the
    outcome never depends on what was imported before, a folder module whose name is also
    another module (the standard library's, an installed package's, one on ``PYTHONPATH``)
    is refused; the modules imported from another scenario's folder (the law's and its
    siblings) are forgotten first, so each scenario gets its own folder's.
    A name the folder does not hold is imported from ``sys.path`` as usual."""
    top = module_name.partition(".")[0]
    folder = folder.resolve()
    local = _beside(folder, top) if top and top.isidentifier() else None
    if local is None:
        return importlib.import_module(module_name)
    ours = set().union(*_FOLDER_MODULES.values())
    elsewhere = None
    if top in sys.builtin_module_names:
        elsewhere = f"the built-in module {top!r}"
    elif top in sys.modules and top not in ours:
        origin = getattr(sys.modules[top], "__file__", None)
        if origin is None or Path(origin).resolve() != local:
            elsewhere = f"the module {top!r} already imported from {shown_path(origin or '?')}"
    else:
        spec = importlib.machinery.PathFinder.find_spec(
            top, [entry for entry in sys.path if not _same_folder(entry, folder)])
        if spec is not None:
            origin = spec.origin or (list(spec.submodule_search_locations or []) or ["?"])[0]
            elsewhere = f"the module {top!r} at {shown_path(origin)}"
    if elsewhere is not None:
        raise _LawShadows(f"{shown_path(local)} beside the scenario has the name of {elsewhere}: "
                          "rename the file")
    for other in [f for f in _FOLDER_MODULES if f != folder]:   # another scenario's modules
        for name in _FOLDER_MODULES.pop(other):
            sys.modules.pop(name, None)
    before = set(sys.modules)
    entry = str(folder)
    sys.path.insert(0, entry)
    try:
        importlib.invalidate_caches()
        module = importlib.import_module(module_name)
    finally:
        try:
            sys.path.remove(entry)
        except ValueError:
            pass
        _FOLDER_MODULES.setdefault(folder, set()).update(
            name for name in set(sys.modules) - before if _inside(sys.modules[name], folder))
    return module


def _inside(module, folder: Path) -> bool:
    origin = getattr(module, "__file__", None)
    try:
        return origin is not None and Path(origin).resolve().is_relative_to(folder)
    except (OSError, RuntimeError, ValueError):
        return False


class _LawShadows(Exception):
    """A law's module beside the scenario that has the name of another module."""


def law_class(law: str, folder: Path, fail) -> type:
    """The class named by a ``"package.module:Class"`` law of a scenario in ``folder``
    (:func:`_import_law_module`: the folder first).  ``fail(problem)`` makes the error
    (a :class:`~harness.errors.ScenarioError` naming the file and ``heading.law``)."""
    module_name, _, class_name = law.partition(":")
    try:
        module = _import_law_module(module_name, folder)
    except INTERRUPTS:
        raise
    except _LawShadows as exc:
        raise fail(str(exc)) from None
    except BaseException as exc:   # any import failure (SystemExit too) is the file's problem
        raise fail(f"cannot import {module_name!r} ({type(exc).__name__}: "
                   f"{str(exc).splitlines()[0] if str(exc) else ''}); a module beside the "
                   f"scenario file is found without PYTHONPATH") from None
    if not hasattr(module, class_name):
        raise fail(f"module {module_name!r} has no {class_name!r} (the module is "
                   f"{shown_path(getattr(module, '__file__', None) or '?')})")
    return getattr(module, class_name)


def _law(reader: _Reader, folder: Path) -> str:
    law = reader.string("law", "integral")
    assert law is not None
    if law in LAWS:
        return law
    if ":" not in law:
        raise reader.fail("law", f"unknown law {law!r}: use one of {', '.join(LAWS)} or "
                                 f'"package.module:Class"{_closest(law, LAWS)}')
    cls = law_class(law, folder, lambda problem: reader.fail("law", problem))
    if not (callable(cls) and callable(getattr(cls, "reset", None))
            and callable(getattr(cls, "command", None))):
        raise reader.fail("law", f"{law} is not a Controller (needs reset() and "
                                 "command(t, outputs, step))")
    return law


def _heading(reader: _Reader, duration: float, folder: Path) -> HeadingSettings:
    law = _law(reader, folder)
    reference, waypoints = reader.pairs("reference"), reader.pairs("waypoints")
    if reference is not None and waypoints is not None:
        raise reader.fail("waypoints", "give at most one of reference and waypoints, not both")
    if reference is not None:
        for (t0, _), (t1, _) in zip(reference, reference[1:]):
            if not t1 > t0:
                raise reader.fail("reference", f"times must increase: {t1:g} after {t0:g}")
        if reference[0][0] < 0.0 or reference[-1][0] >= duration:
            raise reader.fail("reference", f"times must lie in [0, duration = {duration:g} s)")
        for i, (_, theta) in enumerate(reference):
            if abs(theta) > defaults.MAX_REFERENCE_HEADING:
                raise reader.fail("reference", f"entry {i} heading {theta!r} rad is beyond "
                                               f"+-4 pi = {defaults.MAX_REFERENCE_HEADING:.6g} "
                                               "rad: headings are in radians (135 degrees is "
                                               f"{math.radians(135.0)!r})")
    if waypoints is not None and law != "pd":
        raise reader.fail("waypoints", f'waypoints are followed by law = "pd", not {law!r}')
    caps = (("reference", reference, defaults.CONTROLLER_SCHEDULE_MAX, "steps"),
            ("waypoints", waypoints, defaults.CONTROLLER_WAYPOINT_MAX, "waypoints"))
    for key, value, cap, what in caps:
        if law in LAWS and value is not None and len(value) > cap:
            raise reader.fail(key, f"has {len(value)} entries; the built-in laws run in the "
                                   f"controller FMU, which holds at most {cap} {what}")
    if law in ("integral", "pd") and reference is None and waypoints is None:
        reference = ((0.0, 0.0),)
    options = reader.table.get("options", {})
    if not isinstance(options, dict):
        raise reader.fail("options", f"must be a table of keyword arguments, got {_show(options)}")
    if options and ":" not in law:
        raise reader.fail("options", f'only a "module:Class" law takes options, not {law!r}')
    return HeadingSettings(
        law=law, ki=reader.number("ki", defaults.KI, minimum=0.0),
        kp=reader.number("kp", defaults.PD_KP, minimum=0.0),
        kd=reader.number("kd", defaults.PD_KD, minimum=0.0),
        torque_limit=reader.number("torque_limit", math.inf, minimum=0.0, strictly=True,
                                   allow_inf=True),
        reference=reference, waypoints=waypoints,
        acceptance_radius=reader.number("acceptance_radius", defaults.ACCEPTANCE_RADIUS,
                                        minimum=0.0, strictly=True),
        options=dict(options))


def _follower_options(reader: _Reader) -> tuple[float, bool]:
    """``lookahead`` [m] and ``curvature_feedforward`` of the path follower, read alike from
    a [path] or a [plan] table."""
    lookahead = reader.number("lookahead", DEFAULT_LOOKAHEAD, minimum=0.0, strictly=True)
    feedforward = reader.table.get("curvature_feedforward", True)
    if not isinstance(feedforward, bool):
        raise reader.fail("curvature_feedforward", f"must be true or false, got {_show(feedforward)}")
    return lookahead, feedforward


def _check_followed_by_pd(reader: _Reader, heading: HeadingSettings, what: str, key: str) -> None:
    """A [path] or [plan] (``what``) is followed by the PD law, alone: no waypoints and no
    reference schedule beside it; an error names ``key`` of the table."""
    if heading.law != "pd":
        raise reader.fail(key, f'{what} is followed by heading.law = "pd", not {heading.law!r}')
    if heading.waypoints is not None:
        raise reader.fail(key, f"give {what} or heading.waypoints, not both")
    if heading.reference not in (None, ((0.0, 0.0),)):
        raise reader.fail(key, f"give {what} or heading.reference, not both")


def _path(reader: _Reader, heading: HeadingSettings, forcing: ForcingSettings) -> PathSettings:
    """The [path] table: the path is built here, so every problem is found before a run."""
    from ..errors import PathError
    from ..motion import paths

    table = reader.table
    kind = reader.string("type")
    if kind is None:
        raise reader.fail("type", f"missing: give one of {', '.join(PATH_TYPES)}")
    if kind not in PATH_TYPES:
        raise reader.fail("type", f"unknown path type {kind!r}: use one of {', '.join(PATH_TYPES)}"
                                  f"{_closest(kind, PATH_TYPES)}")
    allowed = {"line": ("points",), "polyline": ("points",), "spline": ("points",),
               "circle": ("center", "radius", "direction")}[kind]
    for key in ("points", "center", "radius", "direction"):
        if key in table and key not in allowed:
            raise reader.fail(key, f"not a key of a {kind} path (it takes {', '.join(allowed)})")
    try:
        if kind == "circle":
            raw = table.get("center")
            if raw is None:
                raise reader.fail("center", "missing (required for a circle)")
            if (not isinstance(raw, list) or len(raw) != 2
                    or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in raw)
                    or not all(math.isfinite(v) for v in raw)):
                raise reader.fail("center", f"must be one [x, y] pair of finite numbers, got {_show(raw)}")
            radius = reader.number("radius", minimum=0.0, strictly=True)
            direction = reader.string("direction", "ccw")
            if direction not in ("ccw", "cw"):
                raise reader.fail("direction", f'must be "ccw" or "cw", got {direction!r}')
            path: Any = paths.circle_path(raw, radius, direction)
        else:
            points = reader.pairs("points")
            if points is None:
                raise reader.fail("points", f"missing (required for a {kind})")
            if kind == "line":
                if len(points) != 2:
                    raise reader.fail("points", f"a line takes 2 points [start, end], got {len(points)}")
                path = paths.line_path(points[0], points[1])
            elif kind == "polyline":
                path = paths.polyline_path(points)
            else:
                path = paths.spline_path(points)
    except PathError as exc:
        key = ("center" if "center" in str(exc) else "radius") if kind == "circle" else "points"
        raise reader.fail(key, str(exc)) from None
    lookahead, feedforward = _follower_options(reader)
    speed = None
    if "speed" in table:
        raw_speed = table["speed"]
        segments = len(path.segment_starts)
        if not isinstance(raw_speed, list) or len(raw_speed) != segments:
            raise reader.fail("speed", f"must be an array of {segments} speeds (one per segment, "
                                       f"m/s), got {_show(raw_speed)}")
        values = []
        for i, item in enumerate(raw_speed):
            if (isinstance(item, bool) or not isinstance(item, (int, float))
                    or not (math.isfinite(item) and item > 0.0)):
                raise reader.fail("speed", f"entry {i} must be a finite number > 0 m/s, got {_show(item)}")
            values.append(float(item))
        if forcing.vnet is None:
            raise reader.fail("speed", "needs forcing.vnet (the speeds set the amplitude as vnet does)")
        if forcing.speed_gain > 0.0:
            raise reader.fail("speed", "cannot be combined with forcing.speed_gain (one amplitude law)")
        speed = tuple(values)
    _check_followed_by_pd(reader, heading, "a path", "type")
    return PathSettings(kind, path, lookahead, feedforward, speed)


#: Characters a file name may not hold on any common system (besides control characters).
_FILE_NAME_FORBIDDEN = '/\\<>:"|?*'


def _check_file_name(reader: _Reader, key: str, value: str, derived: list[str]) -> None:
    """Refuse a ``value`` that cannot be a file name everywhere (a separator, a reserved or
    control character, a leading dot, surrounding blanks), or whose longest ``derived``
    file name, written through its temporary (:mod:`harness.fileio`), is over
    ``MAX_FILE_NAME_BYTES``."""
    bad = next((ch for ch in value if ch in _FILE_NAME_FORBIDDEN
                or unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Zl", "Zp")), None)
    if bad is not None:
        raise reader.fail(key, f"must be usable as a file name, got {value!r} (holds {bad!r})")
    if value.startswith(".") or value != value.strip():
        raise reader.fail(key, f"must be usable as a file name (no leading dot or surrounding "
                               f"blanks), got {value!r}")
    longest = max(derived, key=temporary_name_bytes)
    size = temporary_name_bytes(longest)
    if size > defaults.MAX_FILE_NAME_BYTES:
        shown = value if len(value) <= 40 else value[:40] + "..."
        raise reader.fail(key, f"is too long: {shown!r} makes the file name {longest[:40]!r}... of "
                               f"{size} bytes (with its temporary), more than "
                               f"{defaults.MAX_FILE_NAME_BYTES}")


def _reference_file(reader: _Reader, path: Path, reference: str) -> Path:
    """The ``[regression] reference`` CSV: resolved (symbolic links followed) against the
    scenario's folder, and refused unless it stays inside that folder (``--update`` writes
    it), is not the scenario file itself, and has a usable file name."""
    folder = path.parent.resolve()
    if "\0" in reference:
        raise reader.fail("reference", f"must be a file name, got {reference!r}")
    target = (folder / reference).resolve()
    if not target.is_relative_to(folder) or target == folder:
        raise reader.fail("reference", f"{reference!r} leaves the scenario's folder "
                                       f"{shown_path(folder)} (it would write "
                                       f"{shown_path(target)}); give a path inside it")
    if target == path.resolve():
        raise reader.fail("reference", f"{reference!r} is the scenario file itself")
    _check_file_name(reader, "reference", target.name, [target.name])
    return target


def parse_scenario(document: Mapping[str, Any], path: Path) -> Scenario:
    """Validate a parsed TOML ``document`` read from ``path`` (relative paths resolve
    against its folder)."""
    file = shown_path(path)
    _check_keys(file, document)
    section = lambda name: _Reader(file, name, document.get(name, {}))  # noqa: E731
    head = section("scenario")
    name = head.string("name", path.stem)
    assert name is not None
    _check_file_name(head, "name", name,
                     [name + suffix for suffix in OUTPUT_SUFFIXES + (ANIMATION_SUFFIX,)])
    duration = head.number("duration", minimum=0.0, strictly=True)
    step = head.number("step", defaults.COMMUNICATION_STEP, minimum=0.0, strictly=True)
    fmu = head.string("fmu")
    plant = _parameters(section("plant"), SleighParameters())
    model = _parameters(section("model"), plant)
    forcing = _forcing(section("forcing"))
    period = 2.0 * math.pi / forcing.omega
    if step > period / 8.0:
        raise head.fail("step", f"must be <= T/8 = {period / 8.0:.4g} s (the period window "
                                f"needs samples), got {step!r}")
    if duration < period:
        raise head.fail("duration", f"must be at least one period T = {period:.4g} s, got {duration!r}")
    heading = _heading(section("heading"), duration, path.parent)
    path_settings = _path(section("path"), heading, forcing) if "path" in document else None
    if "plan" in document and "path" in document:
        raise ScenarioError(f"{file}: [plan]: give a [plan] (a path planned) or a [path], not both")
    plan_settings = _plan(section("plan"), heading) if "plan" in document else None
    noise = section("disturbance")
    regression = None
    reg = section("regression")
    if "regression" in document:
        reference = reg.string("reference")
        if reference is None:
            raise reg.fail("reference", "missing (the reference CSV, relative to the file)")
        interval = reg.number("interval", 1.0, minimum=0.0, strictly=True)
        if interval < step * (1.0 - 1e-9):
            raise reg.fail("interval", f"must be >= scenario.step = {step!r} s (each sample is a "
                                       f"communication point), got {interval!r}")
        if duration / interval > defaults.MAX_REGRESSION_SAMPLES:
            raise reg.fail("interval", f"duration {duration!r} s / interval {interval!r} s is "
                                       f"{duration / interval:.3g} samples, more than the cap "
                                       f"{defaults.MAX_REGRESSION_SAMPLES}")
        regression = RegressionSettings(
            reference=_reference_file(reg, path, reference),
            interval=interval,
            abs=reg.number("abs", defaults.SCENARIO_REGRESSION_ABS, minimum=0.0),
            rel=reg.number("rel", defaults.SCENARIO_REGRESSION_REL, minimum=0.0))
        if regression.abs == 0.0 and regression.rel == 0.0:
            raise reg.fail("abs", "the band abs + rel |reference| must not be empty")
    fmu_path = None
    if fmu is not None:
        fmu_path = (path.parent / fmu).resolve()
        if not fmu_path.is_file():
            raise head.fail("fmu", f"{fmu!r} is {shown_path(fmu_path)} (relative to the file's "
                                   "folder), which " + ("is not a file" if fmu_path.exists()
                                                        else "does not exist"))
    return Scenario(
        path=path, name=name, duration=duration, step=step,
        fmu=fmu_path,
        plant=plant, model=model, forcing=forcing, heading=heading,
        torque_noise=noise.number("torque_noise", 0.0, minimum=0.0),
        seed=noise.integer("seed", 0, maximum=defaults.MAX_NOISE_SEED), regression=regression, reference_path=path_settings,
        plan=plan_settings)


#: Most obstacles of a [plan] table.
MAX_OBSTACLES = 1_000
#: Largest |coordinate| of a [plan] pose or obstacle [m] (and radius, clearance).
MAX_PLAN_COORDINATE = 1e6
#: Largest plan.time_limit [s] and plan.iterations.
MAX_PLAN_TIME = 3_600.0
MAX_PLAN_ITERATIONS = 1_000_000


@dataclass(frozen=True)
class PlanSettings:
    """A [plan] table: start and goal (x [m], y [m], heading [rad]), obstacles ((x, y, r)
    [m], ...), clearance [m], planner, time_limit [s], seed, iterations, turning_radius [m]
    (None: the minimum the torque limit allows), lookahead [m], curvature_feedforward."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    obstacles: tuple[tuple[float, float, float], ...]
    clearance: float
    planner: str
    time_limit: float
    seed: int
    iterations: int
    turning_radius: float | None
    lookahead: float
    curvature_feedforward: bool


def _numbers(reader: _Reader, key: str, value: Any, size: int, what: str) -> tuple[float, ...]:
    if (not isinstance(value, list) or len(value) != size
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise reader.fail(key, f"must be {what}, got {_show(value)}")
    numbers = tuple(float(v) for v in value)
    if not all(math.isfinite(v) and abs(v) <= MAX_PLAN_COORDINATE for v in numbers):
        raise reader.fail(key, f"must be finite numbers of magnitude <= {MAX_PLAN_COORDINATE:g}, "
                               f"got {value!r}")
    return numbers


def _plan(reader: _Reader, heading: HeadingSettings) -> PlanSettings:
    """The [plan] table; the start and goal are checked against the obstacles here."""
    from ..motion.planning import DEFAULT_ITERATIONS, PLANNERS

    table = reader.table
    poses = {}
    for key in ("start", "goal"):
        if key not in table:
            raise reader.fail(key, "missing (required: [x, y, heading], m and rad)")
        poses[key] = _numbers(reader, key, table[key], 3, "[x, y, heading] (m, m, rad)")
    raw = table.get("obstacles", [])
    if not isinstance(raw, list):
        raise reader.fail("obstacles", f"must be an array of [x, y, r] discs, got {_show(raw)}")
    if len(raw) > MAX_OBSTACLES:
        raise reader.fail("obstacles", f"has {len(raw)} discs, more than the cap {MAX_OBSTACLES}")
    obstacles = []
    for i, item in enumerate(raw):
        disc = _numbers(reader, "obstacles", item, 3, f"[x, y, r] discs (entry {i})")
        if not disc[2] > 0.0:
            raise reader.fail("obstacles", f"entry {i}: the radius must be > 0 m, got {disc[2]!r}")
        obstacles.append(disc)
    clearance = reader.number("clearance", 0.0, minimum=0.0)
    if clearance > MAX_PLAN_COORDINATE:
        raise reader.fail("clearance", f"must be <= {MAX_PLAN_COORDINATE:g} m, got {clearance!r}")
    for key in ("start", "goal"):
        x, y, _ = poses[key]
        for i, (cx, cy, r) in enumerate(obstacles):
            if math.hypot(x - cx, y - cy) < r + clearance:
                raise reader.fail(key, f"({x:g}, {y:g}) is within the clearance {clearance:g} m of "
                                       f"obstacle {i} ({cx:g}, {cy:g}, r = {r:g}): infeasible")
    planner = reader.string("planner", "rrtstar" if obstacles else "dubins")
    if planner not in PLANNERS:
        raise reader.fail("planner", f"unknown planner {planner!r}: use one of "
                                     f"{', '.join(PLANNERS)}{_closest(planner, PLANNERS)}")
    time_limit = reader.number("time_limit", 10.0, minimum=0.0, strictly=True)
    if time_limit > MAX_PLAN_TIME:
        raise reader.fail("time_limit", f"must be <= {MAX_PLAN_TIME:g} s, got {time_limit!r}")
    seed = reader.integer("seed", 1, minimum=1)
    if seed >= 2**32:
        raise reader.fail("seed", f"must be < 2^32, got {seed!r}")
    iterations = reader.integer("iterations", DEFAULT_ITERATIONS, minimum=1)
    if iterations > MAX_PLAN_ITERATIONS:
        raise reader.fail("iterations", f"must be <= {MAX_PLAN_ITERATIONS}, got {iterations!r}")
    radius = None
    if reader.has("turning_radius"):
        radius = reader.number("turning_radius", minimum=0.0, strictly=True)
        if radius > MAX_PLAN_COORDINATE:
            raise reader.fail("turning_radius", f"must be <= {MAX_PLAN_COORDINATE:g} m, got {radius!r}")
    elif not math.isfinite(heading.torque_limit):
        raise reader.fail("turning_radius", "missing: without heading.torque_limit there is no "
                                            "minimum turning radius; give one of them")
    lookahead, feedforward = _follower_options(reader)
    _check_followed_by_pd(reader, heading, "a plan", "start")
    return PlanSettings(poses["start"], poses["goal"], tuple(obstacles), clearance, planner,
                        time_limit, seed, iterations, radius, lookahead, feedforward)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Raises:
        ScenarioError: unreadable file, TOML syntax, or any invalid key (one line).
    """
    path = Path(path)
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{shown_path(path)}: cannot read ({exc.strerror or exc})") from None
    try:
        document = tomllib.loads(text.decode("utf-8"))
    except UnicodeDecodeError:
        raise ScenarioError(f"{shown_path(path)}: not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{shown_path(path)}: invalid TOML ({exc})"
                            f"{_toml_hint(text.decode('utf-8'), str(exc))}") from None
    return parse_scenario(document, path)


#: What a value holds when a user wrote arithmetic or a constant where TOML wants a number.
_ARITHMETIC = re.compile(r"pi|tau|π|[*/]|\d\s*[-+]\s*[\d.(]|\(")
_CONSTANTS = {"pi": math.pi, "tau": math.tau}


def _evaluate(expression: str) -> float | None:
    """The value of ``expression`` if it is arithmetic (+ - * /) on numbers, ``pi`` and
    ``tau`` (``π`` is ``pi``, ``math.pi`` too); else None.  Nothing is executed."""
    if len(expression) > 80:
        return None
    text = expression.replace("π", "pi").replace("math.", "")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError):
        return None

    def value(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) \
                and not isinstance(node.value, bool):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id in _CONSTANTS:
            return _CONSTANTS[node.id]
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            inner = value(node.operand)
            return -inner if isinstance(node.op, ast.USub) else inner
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult,
                                                                 ast.Div)):
            left, right = value(node.left), value(node.right)
            return {ast.Add: left + right, ast.Sub: left - right, ast.Mult: left * right,
                    ast.Div: left / right if right != 0.0 else math.nan}[type(node.op)]
        raise ValueError(node)

    try:
        number = value(tree.body)
    except (ValueError, OverflowError):
        return None
    return number if math.isfinite(number) else None


def _toml_hint(text: str, message: str) -> str:
    """A hint for a TOML error on a line that holds arithmetic or a constant (``3*pi/4``):
    TOML values are literals, so name the number to write."""
    found = re.search(r"at line (\d+)", message)
    lines = text.splitlines()
    if found is None or not 1 <= int(found.group(1)) <= len(lines):
        return ""
    line = lines[int(found.group(1)) - 1].split("#", 1)[0]
    value = line.split("=", 1)[1] if "=" in line else line
    for chunk in re.split(r"[,\[\]{}]", value):
        chunk = chunk.strip()
        if chunk and _ARITHMETIC.search(chunk):
            number = _evaluate(chunk)
            if number is not None:
                return (f"; TOML has no arithmetic or constants: write the number, "
                        f"{number!r} for {chunk}")
            return "; TOML has no arithmetic or constants: write a number (e.g. 2.356194490192345)"
    return ""
