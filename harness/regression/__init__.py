"""Regression of outputs against committed references: the packaged references and their
tolerance funnel (:mod:`.references`), the scenario files' own references
(:mod:`.scenarios`, imported on use: it runs scenarios) and the reports of a run
(:mod:`.report`: HTML with a PNG per failing signal, JUnit XML)."""
from .references import (DEFAULT_DIRECTORY, REGRESSION_SCENARIOS, TOLERANCE_FILE, Band, Deviation,
                         RegressionError, RegressionReport, ScenarioComparison, SignalFunnel,
                         SignalTable, check_references, compare_tables, funnel, funnel_errors,
                         load_bands, read_table, run_regression_scenario, update_references,
                         write_table)

__all__ = ["RegressionError", "Band", "Deviation", "ScenarioComparison", "RegressionReport",
           "SignalFunnel", "funnel", "funnel_errors", "DEFAULT_DIRECTORY", "TOLERANCE_FILE",
           "SignalTable", "REGRESSION_SCENARIOS", "run_regression_scenario", "read_table",
           "write_table", "load_bands", "compare_tables", "check_references", "update_references"]
