"""Prey-predator drone chase simulator on MuJoCo (classic renderer, EGL on the CPU).

Public interface (documented in docs/simulator.md):
- ``load_scenario(name_or_path) -> Scenario``; shipped names: ``shipped_scenarios()``
- ``ChaseSim(scenario, width=640, height=480, seed=None)`` with ``reset()`` and ``step(Command)``
- ``Command(v_forward_mps, yaw_rate_rps, climb_rate_mps)``; ``Observation``, ``Truth``, ``Pose``
- ``pymodel.sim.dataset.export_dataset(...)``: COCO frames + boxes for CNN training
Importing the renderer sets ``MUJOCO_GL=egl`` and ``LP_NUM_THREADS=0`` unless already set.
Names are imported lazily, so ``python -m pymodel`` (which imports ``pymodel.sim.cli`` to build
its parser) does not load MuJoCo or OpenCV for other commands.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "ChaseSim": "pymodel.sim.chase", "Observation": "pymodel.sim.chase", "Pose": "pymodel.sim.chase",
    "Truth": "pymodel.sim.chase", "image_flow_rates": "pymodel.sim.chase",
    "IMU_DTYPE": "pymodel.sim.imu", "PRESETS": "pymodel.sim.imu", "ImuSpec": "pymodel.sim.imu",
    "Command": "pymodel.sim.predator", "ResponseModel": "pymodel.sim.predator",
    "Scenario": "pymodel.sim.scenario", "load_scenario": "pymodel.sim.scenario",
    "scenario_from_dict": "pymodel.sim.scenario", "shipped_scenarios": "pymodel.sim.scenario",
}

__all__ = sorted([*_EXPORTS, "SIMULATOR_VERSION"])

# bump when the same scenario and seed fly a different chase or score its truth differently, so a
# resumed sweep reruns its points (2: the prey steers around obstacles; "in view" needs a clear
# sight line to the prey)
SIMULATOR_VERSION = 2

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs only
    from pymodel.sim.chase import ChaseSim, Observation, Pose, Truth, image_flow_rates  # noqa: F401
    from pymodel.sim.imu import IMU_DTYPE, PRESETS, ImuSpec  # noqa: F401
    from pymodel.sim.predator import Command, ResponseModel  # noqa: F401
    from pymodel.sim.scenario import Scenario, load_scenario, scenario_from_dict, shipped_scenarios  # noqa: F401


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pymodel.sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
