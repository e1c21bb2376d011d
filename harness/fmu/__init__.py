"""The FMU side: :func:`open_plant` and the FMI 2.0 / 3.0 :class:`Plant`\\ s, and packaging."""
from .plant import (OUTPUT_NAMES, STATE_NAMES, Fmi2Plant, Fmi3Plant, ForcingSpec, Plant,
                    Tolerances, default_fmu_path, open_plant)

__all__ = ["OUTPUT_NAMES", "STATE_NAMES", "Fmi2Plant", "Fmi3Plant", "ForcingSpec", "Plant",
           "Tolerances", "default_fmu_path", "open_plant"]
