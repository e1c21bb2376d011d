"""The serialised FMU-state format, version 2, as documented: the doubles in order."""

N_DOUBLES = 29
FIELDS = (["time", "u", "omega", "theta", "x", "y", "phi", "phi_dot", "du_du0", "du_domega0",
           "domega_du0", "domega_domega0", "tau", "tau_rate",
           "tau_accel", "input_time", "m", "I", "I_r", "b", "c", "forcing_amplitude",
           "forcing_frequency", "forcing_phase", "rel_tol", "abs_tol", "sensitivities", "step_hint",
           "last_successful_time"])


def fnv1a(data: bytes) -> int:
    """The checksum of both FMUs' serialised states (sleigh_checksum in fmu/src/common/sleigh_host.c)."""
    h = 1469598103934665603
    for byte in data:
        h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def sealed(data: bytes) -> bytes:
    """data with its last 8 bytes replaced by the checksum of the rest (little-endian)."""
    return bytes(data[:-8]) + fnv1a(bytes(data[:-8])).to_bytes(8, "little")
