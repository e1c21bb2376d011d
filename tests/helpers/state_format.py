"""The serialised FMU-state format, version 1, as documented: the doubles in order."""

N_DOUBLES = 24
FIELDS = (["time", "u", "omega", "theta", "x", "y", "phi", "phi_dot", "tau", "tau_rate",
           "tau_accel", "input_time", "m", "I", "I_r", "b", "c", "forcing_amplitude",
           "forcing_frequency", "forcing_phase", "rel_tol", "abs_tol", "step_hint",
           "last_successful_time"])
