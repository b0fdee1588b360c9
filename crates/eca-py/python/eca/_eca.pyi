"""Type stubs of the compiled module (see the package docstring)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Table = Dict[str, Union[npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.str_]]]

__version__: str

class ConfigError(ValueError):
    """An invalid description or value; the message is the ``eca`` command's."""

    key: Optional[str]
    """The key (``mla.pitch``), where known."""
    value: Optional[str]
    """The rejected value, as given."""
    allowed: Optional[str]
    """What is allowed, in words."""
    closest: Optional[str]
    """The closest valid key, for an unknown one."""

class Description:
    """A validated camera description (micro-lens camera or general design)."""

    @staticmethod
    def from_preset(name: str) -> "Description": ...
    @staticmethod
    def from_file(path: Union[str, "PathLike[str]"]) -> "Description": ...
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Description": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def with_values(self, mapping: Mapping[str, Union[float, int, bool, str]]) -> "Description": ...
    def get(self, key: str) -> Optional[float]: ...
    def build(self) -> "Eca": ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def format(self) -> str:
        """``"micro-lens"`` or ``"design"``."""

class Eca:
    """The Equivalent Camera Array of a camera."""

    def __len__(self) -> int: ...
    @property
    def engine(self) -> str:
        """``"micro-lens"``, ``"design"`` or ``"lattice"``."""
    @property
    def kind(self) -> Optional[str]:
        """``focused``, ``afocal-qw`` or ``afocal-pw`` for a micro-lens camera."""
    @property
    def columns(self) -> List[str]: ...
    def cameras(self, columns: Optional[Sequence[str]] = None) -> Table: ...
    def camera(self, index: int) -> Dict[str, Union[float, int, str, bool]]: ...
    def existence(self) -> Dict[str, Union[bool, int, str]]: ...
    def planes(self) -> Optional[Dict[str, Union[float, str]]]: ...
    def sweep(
        self, key: str, values: ArrayLike, columns: Optional[Sequence[str]] = None
    ) -> Dict[str, Union[npt.NDArray[np.float64], npt.NDArray[np.str_]]]:
        """The cameras at each value of ``key``: 2-D arrays ``(values, cameras)``."""
    def query(self, x: ArrayLike, z: ArrayLike, columns: Optional[Sequence[str]] = None) -> Table: ...
    def axis(
        self, z: ArrayLike, x: Optional[ArrayLike] = None, columns: Optional[Sequence[str]] = None
    ) -> Table: ...
    def see(
        self,
        x: ArrayLike,
        y: ArrayLike,
        z: ArrayLike,
        lens_type: Optional[int] = None,
        columns: Optional[Sequence[str]] = None,
    ) -> Dict[str, Any]:
        """The 3D field of a lattice camera (``eca see``'s columns)."""
    def map(
        self,
        x_range: Tuple[float, float],
        z_range: Tuple[float, float],
        nx: int = 101,
        nz: int = 101,
        columns: Optional[Sequence[str]] = None,
    ) -> Table:
        """The field over an ``(x, z)`` grid (``eca map``): 2-D arrays ``(nz, nx)``, mm."""
    def phase_space(
        self, plane: Union[str, float, None] = None, columns: Optional[Sequence[str]] = None
    ) -> Table:
        """Phase-space cells of every element at ``"pw"`` (default), ``"qw"`` or a z (mm)."""
    def disparity(
        self,
        cameras: Tuple[int, int],
        x: ArrayLike,
        z: ArrayLike,
        y: Optional[ArrayLike] = None,
    ) -> Table:
        """Disparity ``u_i - u_j`` (virtual pixels) of points between two cameras."""
    def validity(
        self, rays: int = 101, columns: Optional[Sequence[str]] = None
    ) -> Dict[str, Any]:
        """Each virtual camera's chief rays traced through the real main lens
        (a prescription) against the first-order camera, as ``eca validity``
        writes them (docs/validity.md)."""
        ...
    def depth(
        self,
        cameras: Tuple[int, int],
        *,
        disparity: Optional[ArrayLike] = None,
        z: Optional[ArrayLike] = None,
        sigma: float = 0.0,
        columns: Optional[Sequence[str]] = None,
    ) -> Table:
        """Depth from disparity, or disparity at depths, of a lattice camera (``eca depth``)."""
    def to_pandas(self, columns: Optional[Sequence[str]] = None) -> Any: ...

def presets() -> List[str]: ...
def keys() -> List[str]: ...
def lens(
    prescription: Union[str, "PathLike[str]"], columns: Optional[Sequence[str]] = None
) -> Dict[str, float]:
    """First-order data of a lens prescription (``eca lens``'s columns, mm)."""
def simulate_rays(
    description: Description,
    displacements: ArrayLike,
    *,
    noise: float = 0.0,
    noise_angle_deg: Optional[float] = None,
    seed: int = 0,
    tilt_deg: float = 0.0,
) -> Table:
    """The first-order world ray of every pixel at each main-lens displacement (mm)."""
def fit(
    description: Description,
    rays: Union[str, "PathLike[str]", Mapping[str, ArrayLike]],
    *,
    exclude: int = 0,
) -> Dict[str, Any]:
    """The paper's global fit of the main lens to ray data (Sec. VI-B)."""
