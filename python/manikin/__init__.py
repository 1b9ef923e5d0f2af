"""manikin: a virtual human in a product's CAD scene, from Python.

Load a scenario, build members and manikins, compute forward kinematics and Jacobians as numpy
arrays, query collisions, plan the hand's reach with the greedy SOO search and an advisor
written in Python that answers its stalls, evaluate the motion (torques, fatigue, RULA,
visibility) and read the results. SI units throughout: m, rad, s, N. docs/python.md.

    import manikin
    s = manikin.load_scenario("examples/maintenance/housing-male-p50.yaml")
    result = manikin.plan_scenario(s, advisor=manikin.GuideAdvisor({1: [[0.14, -0.2, 1.0], [0.18, -0.2, 1.1]]}))
    print(result.status, result.final_distance)

The compiled part is ``manikin._manikin`` (pybind11); numpy is needed by the calls that take
or give arrays, not by the import.
"""

from __future__ import annotations

from typing import Dict, Iterable, List, Mapping, Optional, Sequence

from . import _manikin
from ._manikin import *  # noqa: F401,F403  (the bound API; _manikin.pyi lists it)
from ._manikin import Intervention, KinematicModel, Stall, __version__

__all__ = [name for name in dir(_manikin) if not name.startswith("_")] + [
    "GuideAdvisor",
    "population",
    "frame_positions",
    "__version__",
]


class GuideAdvisor:
    """An advisor that answers given stalls with guide points for the hand.

    ``guides`` maps a stall number (1-based, over the whole task sequence) to the points
    (m, world) the hand walks through in order; a stall without an entry gets no help
    (the planner then reports it). Every call is recorded in ``calls`` (the Stall objects).
    """

    name = "python-guide"

    def __init__(self, guides: Mapping[int, Sequence[Sequence[float]]]):
        self.guides: Dict[int, List[List[float]]] = {
            int(k): [list(map(float, p)) for p in v] for k, v in guides.items()
        }
        self.calls: List[Stall] = []

    def advise(self, stall: Stall) -> Optional[List[Intervention]]:
        self.calls.append(stall)
        points = self.guides.get(stall.stall_index)
        if not points:
            return None
        return [Intervention.follow_points(points, note=f"guide for stall {stall.stall_index}")]


def population(
    sexes: Iterable[str] = ("female", "male"), percentiles: Iterable[float] = (5, 50, 95)
) -> List[str]:
    """Member descriptions for every sex x stature percentile: ['female P5', ..., 'male P95']."""
    out = []
    for sex in sexes:
        for p in percentiles:
            out.append(f"{sex} P{p:g}")
    return out


def frame_positions(model: KinematicModel, q) -> "numpy.ndarray":  # noqa: F821
    """Every frame's origin (num_frames x 3, m) at posture q: forward_kinematics(model, q)[:, :3, 3]."""
    return _manikin.forward_kinematics(model, q)[:, :3, 3]
