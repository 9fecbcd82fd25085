"""Input checks shared by every op: each failure is a ``ValueError`` naming the argument."""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np

from foveacl.errors import InputTypeError, InputValueError
from foveacl.machine.dimensions import FOVEA


def fovea_stack(name: str, x: np.ndarray) -> np.ndarray:
    """View a (128, 128) or (N, 128, 128) array as (N, 128, 128), N >= 1."""
    if x.ndim == 2:
        x = x[np.newaxis]
    if x.ndim != 3 or x.shape[1:] != (FOVEA, FOVEA):
        raise InputValueError(
            f"{name}: expected shape (N, {FOVEA}, {FOVEA}) or ({FOVEA}, {FOVEA}), got {x.shape}"
        )
    if x.shape[0] == 0:
        raise InputValueError(f"{name}: empty batch (N = 0); give at least one fovea")
    return x


def gray_array(name: str, x: object) -> np.ndarray:
    """Check a gray fovea array and return it as C-contiguous float32 (N, 128, 128).

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    x : array_like
        uint8 (converted exactly) or float32 pixels; every value finite.

    Raises
    ------
    ValueError
        Wrong shape, wrong dtype, an empty batch, or a NaN / infinite pixel.
    """
    if not isinstance(x, np.ndarray):
        raise InputTypeError(
            f"{name}: expected a numpy array or a GrayBatch, got {type(x).__name__}"
        )
    if x.dtype not in (np.uint8, np.float32):
        raise InputValueError(
            f"{name}: expected dtype float32 or uint8, got {x.dtype}; convert with "
            f"{name}.astype(np.float32)"
        )
    x = fovea_stack(name, x)
    if x.dtype == np.float32:
        bad = ~np.isfinite(x)
        if bad.any():
            fovea, row, col = np.argwhere(bad)[0]
            raise InputValueError(
                f"{name}: {int(bad.sum())} pixel(s) are NaN or infinite, the first at fovea "
                f"{fovea}, row {row}, column {col}"
            )
    return np.ascontiguousarray(x, dtype=np.float32)


def binary_array(name: str, x: object) -> np.ndarray:
    """Check a binary fovea array and return it as C-contiguous uint8 0/1 (N, 128, 128).

    Parameters
    ----------
    name : str
        The argument's name, for the error message.
    x : array_like
        bool, or an integer array holding only 0 and 1.

    Raises
    ------
    ValueError
        Wrong shape, wrong dtype, other values than 0 and 1, or an empty batch.
    """
    if not isinstance(x, np.ndarray):
        raise InputTypeError(
            f"{name}: expected a numpy array or a BinaryBatch, got {type(x).__name__}"
        )
    if x.dtype != np.bool_:
        if not np.issubdtype(x.dtype, np.integer):
            raise InputValueError(f"{name}: expected dtype bool, got {x.dtype}; use {name} > 0")
        if x.size and (x.min() < 0 or x.max() > 1):
            raise InputValueError(
                f"{name}: a binary fovea holds 0 and 1 only, found values in "
                f"[{x.min()}, {x.max()}]; use {name} > 0"
            )
    x = fovea_stack(name, x)
    return np.ascontiguousarray(x, dtype=np.uint8)


def finite_scalar(name: str, value: object) -> float:
    """Check a real, finite scalar and return it as float."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (Real, np.number)):
        raise InputTypeError(f"{name}: expected a real number, got {type(value).__name__}")
    as_float = float(value)
    if not math.isfinite(as_float):
        raise InputValueError(f"{name}: expected a finite number, got {as_float}")
    return as_float


def whole_number(name: str, value: object, minimum: int, maximum: int | None = None) -> int:
    """Check an integer (not a bool) in ``minimum`` .. ``maximum`` and return it as int.

    Raises
    ------
    InputTypeError
        Not an integer (a float such as 2.5 included).
    InputValueError
        Outside the range.
    """
    if type(value) is int and value >= minimum and (maximum is None or value <= maximum):
        return value  # the common case, without building the message
    expected = f"{name}: expected an integer >= {minimum}"
    expected += "" if maximum is None else f" and <= {maximum}"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (Integral, np.integer)):
        raise InputTypeError(f"{expected}, got {type(value).__name__} {value!r}")
    number = int(value)
    if number < minimum or (maximum is not None and number > maximum):
        raise InputValueError(f"{expected}, got {number}")
    return number
