"""Scenario files (TOML, issue 10): parsing/validation (:mod:`.spec`), running and metrics
(:mod:`.run`), outputs (:mod:`.output`), several files side by side (:mod:`.batch`); their regression references are :mod:`harness.regression.scenarios`."""
from .batch import run_scenarios
from .run import ScenarioResult, ScenarioSetup, metrics, prepare, run_scenario
from .spec import Scenario, load_scenario, parse_scenario

__all__ = ["Scenario", "load_scenario", "parse_scenario", "ScenarioSetup", "ScenarioResult",
           "prepare", "run_scenario", "metrics", "run_scenarios"]
