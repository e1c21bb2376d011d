"""Every tunable default of the harness, in one place: the library's keyword defaults and
the CLI's option defaults both read these names, so they cannot disagree.

Units are SI; equation numbers refer to V. Fedonyuk and P. Tallapragada, "Sinusoidal
control and limit cycle analysis of the dissipative Chaplygin sleigh".  Algorithm-internal
constants (line-search factors, polishing rules) stay beside the algorithm they tune.
"""
from __future__ import annotations

import math

# -- the FMU ------------------------------------------------------------------------------
#: Environment variables naming the FMI 2.0 / FMI 3.0 FMU used when no path is given.
FMU_ENVIRONMENT_VARIABLE = "SLEIGH_FMU"
FMU3_ENVIRONMENT_VARIABLE = "SLEIGH_FMU3"
#: File names of the FMUs packaged as data of the ``harness`` package (``harness/data/``).
FMU_FILE_NAME = "ChaplyginSleigh.fmu"
FMU3_FILE_NAME = "ChaplyginSleigh-fmi3.fmu"
#: The embedded Dormand-Prince integrator's tolerances (FMU parameters rel_tol, abs_tol).
REL_TOL = 1e-10
ABS_TOL = 1e-12

# -- the sleigh (paper Section 2; alpha = I + I_r + m b^2 = 2.5) -----------------------------
MASS = 1.0            # m, kg
INERTIA = 1.0         # I, kg m^2
ROTOR_INERTIA = 0.5   # I_r, kg m^2
WHEEL_OFFSET = 1.0    # b, m
DAMPING = 0.5         # c, N s/m

# -- forcing and feedforward (Sections 3-5) -------------------------------------------------
FORCING_FREQUENCY = 1.0   # Omega, rad/s
MIN_FORCING_FREQUENCY = 1e-6  # rad/s, the controller FMU's least forcing_frequency
HARMONICS = 1             # K harmonic pairs of the harmonic balance
FEEDFORWARD_SIGN = -1     # branch of A; the paper's Section 5 uses the negative one
TARGET_VNET = 0.2         # v_net, m/s (Section 5)

# -- the turn (Section 6.2) -----------------------------------------------------------------
KI = 0.003                  # K_I, N m/(rad s)
TURN_TIME = 150.0           # s
TURN_DURATION = 300.0       # s
COMMUNICATION_STEP = 0.05   # s (see harness.control.integral for the choice)
HEADING_BEFORE = 0.0        # rad
HEADING_AFTER = 0.5 * math.pi  # rad
SETTLING_FRACTION = 0.02    # settling band, fraction of the reference step

# -- limit cycles and sweeps (Section 7) ----------------------------------------------------
TRANSIENT_PERIODS = 4       # periods from rest before Newton shooting
SAMPLES_PER_PERIOD = 256    # samples of the measured period
SHOOTING_TOLERANCE = 1e-10  # residual max|P(x) - x| / max|x| (relative to the state)
SCHEDULER_TIMEOUT = 10.0    # s to wait for a Dask scheduler
WORKER_TIMEOUT = 30.0       # s a Dask sweep waits with no worker before it gives up (exit 2)
CLOSED_PATH_MAX_AMPLITUDE = 200.0  # N m, closed paths searched in (0, max]
PATH_PERIODS = 10           # periods of a steady path shown (Fig. 11)

# -- caps on sizes (issue 9, item 6): checked up front, one line and exit 2 ------------------
# Derived for a machine with a few GB of memory and a user who waits minutes, not days.
#: Points of a sweep grid: every row is held in memory (~1 kB with its CSV line and dict
#: entry) and costs ~10 ms of shooting, so 1e6 points are ~1 GB and ~3 CPU-hours.
MAX_GRID_POINTS = 1_000_000
#: Values of one SPEC axis (LO:HI:N or a list): the same bound as the whole grid.
MAX_SPEC_VALUES = MAX_GRID_POINTS
#: Local worker processes (each holds ~100 MB: numpy, scipy, fmpy and the FMU).
MAX_WORKERS = 256
#: Seconds to wait for a scheduler or for a cluster's workers: one day.
MAX_TIMEOUT = 86_400.0
#: Communication steps of one closed-loop run (turn): measured ~400 B and ~30 us per step
#: (120 000 steps: +44 MB, 3.7 s), so 2e6 steps are ~0.8 GB and about a minute.
MAX_LOOP_STEPS = 2_000_000
#: Samples of one forcing period (each a doStep, 9 floats kept): measured +45 MB at 1e5.
MAX_SAMPLES_PER_PERIOD = 100_000
#: Forcing periods from rest before the shooting (each ~1-10 ms).
MAX_TRANSIENT_PERIODS = 100_000
#: Periods of a steady path shown (Fig. 11; kept at SAMPLES_PER_PERIOD samples each).
MAX_PATH_PERIODS = 10_000
#: Harmonic pairs of the harmonic balance (dense (2K+1)-square Jacobians, K^3 time).
MAX_HARMONICS = 200
#: Bracketing grid points of the closed-path search (each a shooting, ~10 ms).
MAX_CLOSED_PATH_GRID = 100_000
#: Widest regression band (tolerances.json, abs in signal units and rel): 1e-3 is five
#: orders above the committed bands (1e-8 .. 1e-7) and below a change visible in a figure;
#: a wider band (e.g. 1e300) would pass any output.
MAX_REGRESSION_BAND_ABS = 1e-3
MAX_REGRESSION_BAND_REL = 1e-3
#: Timed repeats of a benchmark (each a few seconds).
MAX_BENCH_REPEATS = 1_000

# -- archives (FMUs and SSP archives): checked before anything is read or unpacked --------
# The shipped FMUs hold ~230 kB uncompressed and the SSP ~130 kB; a vendor FMU's binaries
# may reach ~100 MB.  A bomb (1 MB deflating to 1 GB) is refused from these before any
# byte is inflated, and the reader stops at them even when the headers lie.
#: Entries of one archive.
MAX_ARCHIVE_ENTRIES = 10_000
#: Uncompressed bytes of one entry.
MAX_ARCHIVE_ENTRY_BYTES = 256 * 2**20
#: Uncompressed bytes of all entries of one archive (what an unpack writes).
MAX_ARCHIVE_BYTES = 512 * 2**20
#: Uncompressed bytes of an XML entry read into memory (``SystemStructure.ssd``,
#: ``modelDescription.xml``, ``.ssv``): a parsed tree holds ~10 times its text.
MAX_ARCHIVE_XML_BYTES = 16 * 2**20

# -- commands -------------------------------------------------------------------------------
REPRODUCE_OUT = "results"
BENCH_REPEATS = 5
#: (n_A, n_Omega) of the Fig. 9 grid thinned for `sleigh bench`'s shooting against C.
BENCH_SHOOTING_RESOLUTION = (11, 10)
#: Points of the scaling sweeps of `sleigh bench --scaling` (time and peak memory).
BENCH_SCALING_COUNTS = (1_000, 10_000, 100_000)
#: Points of the Dask efficiency sweep (1 worker vs 2; start-up costs ~1 s of 30 s at 10k).
BENCH_DASK_POINTS = 10_000
#: The grid of `sleigh bench --sweep` (the whole Fig. 9 grid, 1640 points) and its timed
#: repeats (medians; at least 2).
BENCH_SWEEP_AMPLITUDE = "0:40:41"
BENCH_SWEEP_OMEGA = "0.5:20:40"
BENCH_SWEEP_REPEATS = 3
FEEDFORWARD_MAX_AMPLITUDE = 1000.0  # N m, the feedforward searches 0 < |A| <= this
FEEDFORWARD_EXACT_TOLERANCE = 1e-9  # m/s, |v_net - target| of the exact (shooting) feedforward
TRUNCATION_WARNING = 0.01   # warn when the HB truncation estimate exceeds this fraction of v_net

# -- scenario files (harness.scenarios, `sleigh run`) -----------------------------------
PD_KP = 0.12                # kp, N m/rad, of the PD heading law
PD_KD = 0.6                 # kd, N m s/rad
MAX_NOISE_SEED = 2**31 - 1  # [disturbance] seed: the controller FMU's Int32 seed
ACCEPTANCE_RADIUS = 1.0     # m, a waypoint is reached within this of the period-mean position
RUN_OUT = "runs"            # `sleigh run` output folder
ANIMATION_FRAMES = 200      # `sleigh run --animate`: at most this many frames per GIF
ANIMATION_FPS = 20.0        # frames per second of the GIF
SCENARIO_DIRECTORY = "scenarios"   # the scenario files `sleigh regression` checks
SCENARIO_REGRESSION_ABS = 1e-8     # default band of a scenario's [regression] reference
SCENARIO_REGRESSION_REL = 1e-8
#: At most this many samples (duration / [regression] interval) in a scenario's reference.
MAX_REGRESSION_SAMPLES = 100_000
#: At most this many points in a heading reference schedule or a waypoint list.
MAX_SCHEDULE_POINTS = 10_000
#: The controller FMU's capacities (fmu/src/controller/controller_parameters.h), which the built-in
#: laws run on: reference steps (a "module:Class" law's reference may have MAX_SCHEDULE_POINTS)
#: and waypoints.
CONTROLLER_SCHEDULE_MAX = 16
CONTROLLER_WAYPOINT_MAX = 64
#: The time column of every CSV the project writes (FMI's name of the independent variable).
TIME_COLUMN = "time"
MAX_REFERENCE_HEADING = 4.0 * 3.141592653589793  # rad: |theta_r| above this is refused (degrees by mistake?)
#: The longest file name (bytes) a scenario may make, its temporary included (ext4, xfs, ...).
MAX_FILE_NAME_BYTES = 255

# -- the native master (harness.native, issue 13) -------------------------------------------
#: Environment variables naming the controller FMU and the native master library used when
#: no path is given (./build.sh sanitize points them at the sanitizer builds).
CONTROLLER_FMU_ENVIRONMENT_VARIABLE = "SLEIGH_CTRL_FMU"
MASTER_LIBRARY_ENVIRONMENT_VARIABLE = "SLEIGH_MASTER_LIB"
#: File names of the controller FMU and of the native master packaged in ``harness/data/``.
CONTROLLER_FMU_FILE_NAME = "SleighController.fmu"
MASTER_LIBRARY_STEM = "sleigh_master"
#: The shooting kernel (harness.native.shooting, issue 20): its environment variable and the
#: stem of the library packaged in ``harness/data/``; no library there: the pure-Python path.
SHOOTING_LIBRARY_ENVIRONMENT_VARIABLE = "SLEIGH_SHOOTING_LIB"
SHOOTING_LIBRARY_STEM = "sleigh_shooting"
#: The turn's SSP archive packaged in ``harness/data/`` (``sleigh system``'s default archive).
SSP_FILE_NAME = "SleighTurn.ssp"
#: Closed-loop engines of the turn: the native master with the controller FMU, or the
#: Python controllers through run_closed_loop; None chooses native when it is available.
TURN_ENGINES = ("native", "python")
