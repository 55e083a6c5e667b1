from os import PathLike
from typing import Any, Literal, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Effect = Literal["auto", "on", "off"]
_Path = Union[str, "PathLike[str]"]

class Picture:
    @property
    def pixels(self) -> npt.NDArray[np.float32]: ...
    @property
    def view(self) -> Optional[str]: ...
    @property
    def exposure(self) -> float: ...
    @property
    def primaries(self) -> Optional[Tuple[Tuple[float, float], ...]]: ...
    @property
    def format(self) -> str: ...
    @property
    def shape(self) -> Tuple[int, int]: ...

def read(path: _Path, layer: Optional[str] = ...) -> Picture: ...
def write(path: _Path, array: npt.ArrayLike, depth: Optional[int] = ...) -> None: ...
def tonemap(
    picture: Union[Picture, npt.NDArray[np.float32]],
    *,
    luminance_scale: Optional[float] = ...,
    fov: Union[None, float, Tuple[float, Optional[float]]] = ...,
    projection: Optional[str] = ...,
    view: Optional[str] = ...,
    contrast: Literal["human", "linear", "none"] = ...,
    veil: _Effect = ...,
    acuity: _Effect = ...,
    color: _Effect = ...,
    display_max: float = ...,
    display_range: float = ...,
    compat: Literal["paper", "pcond"] = ...,
    output: Literal["srgb8", "linear", "native"] = ...,
    strict: bool = ...,
) -> Tuple[npt.NDArray[Any], dict]: ...
def threshold(la: npt.NDArray[np.float64], model: Literal["paper", "pcond"] = ...) -> npt.NDArray[np.float64]: ...
def acuity(la: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def mesopic_fraction(l: npt.NDArray[np.float64], compat: Literal["paper", "pcond"] = ...) -> npt.NDArray[np.float64]: ...
def scotopic(xyz: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def veil(
    directions: npt.NDArray[np.float64],
    luminances: npt.NDArray[np.float64],
    weight: Literal["exact", "paper"] = ...,
    opening: float = ...,
    fraction: float = ...,
) -> npt.NDArray[np.float32]: ...
def foveal_image(
    picture: npt.NDArray[np.float32],
    fov: Tuple[float, Optional[float]],
    projection: str = ...,
    luminance_scale: float = ...,
    spacing: float = ...,
) -> npt.NDArray[np.float64]: ...
def adjust(
    la: npt.NDArray[np.float64],
    contrast: Literal["human", "linear", "none"] = ...,
    display_max: float = ...,
    display_range: float = ...,
    bins: int = ...,
) -> Tuple[npt.NDArray[np.float64], str]: ...
