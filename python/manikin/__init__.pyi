"""Type stubs of the package manikin: the compiled API (_manikin.pyi) and the pure-Python helpers."""

from typing import Dict, Iterable, List, Mapping, Optional, Sequence

import numpy
import numpy.typing

from ._manikin import *
from ._manikin import Intervention, KinematicModel, Stall, __version__

class GuideAdvisor:
    """An advisor that answers given stalls (1-based numbers) with guide points (m, world)."""

    name: str
    guides: Dict[int, List[List[float]]]
    calls: List[Stall]
    def __init__(self, guides: Mapping[int, Sequence[Sequence[float]]]) -> None: ...
    def advise(self, stall: Stall) -> Optional[List[Intervention]]: ...

def population(sexes: Iterable[str] = ..., percentiles: Iterable[float] = ...) -> List[str]:
    """Member descriptions for every sex x stature percentile: ['female P5', ..., 'male P95']."""

def frame_positions(model: KinematicModel, q: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
    """Every frame's origin (num_frames x 3, m) at posture q."""
