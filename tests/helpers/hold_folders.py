"""``python -m helpers.hold_folders`` opens the sleigh FMU as a plant and the controller FMU
as the native master's controller (the harness unpacks each into a temporary folder of its
own), prints ``ready`` and waits to be killed."""
from __future__ import annotations

import time

from harness.fmu.plant import open_plant
from harness.native.master import ControllerFmu
from helpers.paths import CONTROLLER_FMU_PATH, FMU_PATH


def main() -> None:
    with open_plant(FMU_PATH), ControllerFmu(CONTROLLER_FMU_PATH):
        print("ready", flush=True)
        time.sleep(120)


if __name__ == "__main__":
    main()
