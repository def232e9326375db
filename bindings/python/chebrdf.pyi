"""Type stubs of the chebrdf extension module (bindings/python/src/lib.rs; docs/interop.md)."""

from os import PathLike
from typing import Any, Sequence, overload, Literal

import numpy as np
import numpy.typing as npt

__version__: str
FLAG_BACK: int
"""d <= 0: back-facing, output 0."""
FLAG_D_CLAMPED: int
"""d > 1 (a not-quite-unit vector) was clamped to 1."""
FLAG_N_BAD: int
"""The exponent code addresses no ROM word: output 0."""
FLAG_BEYOND: int
"""The argument lies at or past the cut point: output 0."""
FLAG_LIGHT_BEHIND: int
"""Phong: L . N <= 0, the light is behind the surface: d = 0 (FLAG_BACK too), output 0."""

class Error(ValueError):
    """A configuration or input the model refuses; the message is the CLI's error line."""

_Codes = npt.ArrayLike  # integer array of shape (k, P), P = len(Unit.ports)
_Floats = npt.ArrayLike

class Unit:
    """A configured unit's bit-true model: Unit(**config) with the keys of a configuration
    file (unit, model, arg, coef, micro, n_max, n_set, w_in, w_d, w_x, w_coef, w_out, tol,
    rounding, overflow, log_segments, log_frac, p_frac, exp_segments, exp_frac, target_mhz,
    part)."""

    def __init__(self, **config: Any) -> None: ...
    @staticmethod
    def from_config(path: str | PathLike[str]) -> Unit:
        """A configuration file, or an exported vector set's manifest.json."""
    def with_kernel(self, kernel: Literal["auto", "scalar", "avx2", "avx512"]) -> Unit: ...
    @overload
    def eval(self, codes: _Codes, flags: Literal[False] = ...) -> npt.NDArray[np.uint16]: ...
    @overload
    def eval(
        self, codes: _Codes, flags: Literal[True]
    ) -> tuple[npt.NDArray[np.uint16], npt.NDArray[np.uint8]]: ...
    @overload
    def eval_one(self, codes: Sequence[int], flags: Literal[False] = ...) -> int: ...
    @overload
    def eval_one(self, codes: Sequence[int], flags: Literal[True]) -> tuple[int, int]: ...
    @overload
    def eval_float(self, *arrays: _Floats, flags: Literal[False] = ...) -> npt.NDArray[np.uint16]:
        """blinn (normals, halves, exponents); phong (normals, lights, views, exponents);
        core (x, exponents). Vectors (k, 3) float, exponents (k,) int."""
    @overload
    def eval_float(
        self, *arrays: _Floats, flags: Literal[True]
    ) -> tuple[npt.NDArray[np.uint16], npt.NDArray[np.uint8]]: ...
    def quantise(self, *arrays: _Floats) -> npt.NDArray[np.int64]:
        """The (k, P) port codes eval_float sends."""
    def golden(self, codes: _Codes) -> npt.NDArray[np.uint16]:
        """The float golden model on port codes."""
    def ideal(self, *arrays: _Floats) -> npt.NDArray[np.float64]:
        """Ideal cos^n in [0, 1] of float inputs given as to eval_float."""
    @property
    def latency(self) -> int: ...
    @property
    def interval(self) -> int: ...
    @property
    def params(self) -> dict[str, int]:
        """The params.vh localparams (without the vector-set counts)."""
    @property
    def defines(self) -> list[str]: ...
    @property
    def ports(self) -> list[str]:
        """The columns of a row of codes (names of rtl_model/brdf_unit.v's ports)."""
    @property
    def config(self) -> dict[str, Any]: ...
    @property
    def w_out(self) -> int: ...
    @property
    def kernel(self) -> str: ...

def quantise(unit: Unit, *arrays: _Floats) -> npt.NDArray[np.int64]:
    """unit.quantise(*arrays)."""
