"""Size limits and careful readers for untrusted array files.

Every loader checks what a file *claims* (an image header's width x height, an ``.npy``
header's shape, a TIFF page's shape, a MovingAI header) against :func:`max_cells`
before it allocates anything of that size, and reads NumPy files itself so that a
header claiming 10^9 cells, an object array or a truncated member ends in a
:class:`~scoutplan.errors.MapError`, never in a ``MemoryError``, a pickle or a
``BadZipFile`` traceback.

The limit is ``SCOUTPLAN_MAX_CELLS`` if set, else 8192 x 8192 cells (the largest
procedural scene): at ~100 bytes per cell over an episode that is several GB already.
"""

from __future__ import annotations

import ast
import math
import os
import struct
import zipfile
import zlib
from typing import IO, Any

import numpy as np

from scoutplan.errors import MapError

__all__ = ["DEFAULT_MAX_CELLS", "MAX_CELLS_ENV", "check_cells", "max_cells", "read_npy",
           "read_npz", "scalar"]

DEFAULT_MAX_CELLS = 8192 * 8192
MAX_CELLS_ENV = "SCOUTPLAN_MAX_CELLS"
_ALLOWED_KINDS = "biuf"  # bool, signed, unsigned, float: what a map array can be
_MAX_HEADER = 1 << 16  # bytes of an .npy header we are willing to parse


def max_cells() -> int:
    """The largest grid (cells) any loader builds: ``$SCOUTPLAN_MAX_CELLS`` or 8192²."""
    raw = os.environ.get(MAX_CELLS_ENV)
    if raw is None or not raw.strip():
        return DEFAULT_MAX_CELLS
    try:
        n = int(raw)
    except ValueError:
        raise MapError(f"{MAX_CELLS_ENV}={raw!r} is not an integer number of cells") from None
    if n < 1:
        raise MapError(f"{MAX_CELLS_ENV}={raw!r} must be >= 1")
    return n


def check_cells(shape: tuple[int, ...] | int, what: str) -> None:
    """Raise if ``shape`` (or a cell count) exceeds :func:`max_cells`.

    Raises
    ------
    MapError
        ``"<what>: <shape> is N cells, more than the limit of M ..."``.
    """
    n = shape if isinstance(shape, int) else math.prod(int(s) for s in shape)
    limit = max_cells()
    if n > limit:
        shown = "x".join(str(s) for s in shape) if not isinstance(shape, int) else f"{n}"
        raise MapError(f"{what}: {shown} is {n:,} cells, more than the limit of {limit:,} "
                       f"(set {MAX_CELLS_ENV} to allow larger maps)")


# -- .npy / .npz --------------------------------------------------------------------------
def _read_exact(f: IO[bytes], n: int, what: str) -> bytes:
    data = f.read(n)
    if len(data) != n:
        raise MapError(f"{what}: truncated (expected {n} bytes, found {len(data)})")
    return data


def _parse_header(f: IO[bytes], what: str) -> tuple[np.dtype, tuple[int, ...], bool]:
    magic = _read_exact(f, 8, what)
    if magic[:6] != b"\x93NUMPY":
        raise MapError(f"{what}: not a NumPy .npy array")
    major = magic[6]
    if major == 1:
        (hlen,) = struct.unpack("<H", _read_exact(f, 2, what))
    elif major in (2, 3):
        (hlen,) = struct.unpack("<I", _read_exact(f, 4, what))
    else:
        raise MapError(f"{what}: unsupported .npy format version {major}")
    if hlen > _MAX_HEADER:
        raise MapError(f"{what}: .npy header of {hlen} bytes is not plausible")
    text = _read_exact(f, hlen, what).decode("latin1" if major < 3 else "utf-8", "replace")
    try:
        d = ast.literal_eval(text.strip())
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        raise MapError(f"{what}: corrupt .npy header") from None
    if not isinstance(d, dict) or set(d) != {"descr", "fortran_order", "shape"}:
        raise MapError(f"{what}: corrupt .npy header")
    shape, fortran = d["shape"], d["fortran_order"]
    if not isinstance(shape, tuple) or not all(
            isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in shape) or \
            not isinstance(fortran, bool) or len(shape) > 32:
        raise MapError(f"{what}: corrupt .npy header (shape {shape!r})")
    try:
        dtype = np.lib.format.descr_to_dtype(d["descr"])
    except (TypeError, ValueError, KeyError):
        raise MapError(f"{what}: unknown .npy dtype {d['descr']!r}") from None
    return dtype, shape, fortran


def _read_array(f: IO[bytes], what: str) -> np.ndarray:
    dtype, shape, fortran = _parse_header(f, what)
    if dtype.hasobject:
        raise MapError(f"{what}: holds Python objects ({dtype}); only numbers are read "
                       "(object arrays would need pickle)")
    if dtype.kind not in _ALLOWED_KINDS or dtype.names is not None or dtype.subdtype:
        raise MapError(f"{what}: has dtype {dtype}; expected booleans, integers or floats")
    check_cells(shape, what)
    count = math.prod(shape)
    data = _read_exact(f, count * dtype.itemsize, what)
    a = np.frombuffer(bytearray(data), dtype=dtype, count=count)  # writable, like np.load
    return a.reshape(shape[::-1]).T if fortran else a.reshape(shape)


def read_npy(path: str | os.PathLike[str]) -> np.ndarray:
    """The array of a ``.npy`` file, checked before it is read.

    Raises
    ------
    MapError
        Unreadable, corrupt, truncated, non-numeric (object, string, structured) or
        more cells than :func:`max_cells`; the message starts with the file name.
    """
    what = os.fspath(path)
    try:
        with open(path, "rb") as f:
            return _read_array(f, what)
    except OSError as e:
        raise MapError(f"{what}: cannot read ({e.strerror or e})") from None


def read_npz(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` archive by name, each checked before it is read.

    Members not ending in ``.npy`` are ignored (NumPy writes none).

    Raises
    ------
    MapError
        As :func:`read_npy`, for the archive or any member (``file.npz[cost]: ...``).
    """
    what = os.fspath(path)
    arrays: dict[str, np.ndarray] = {}
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                if not info.filename.endswith(".npy") or info.is_dir():
                    continue
                name = info.filename[:-4]
                where = f"{what}[{name}]"
                # The declared size bounds what inflating can produce: refuse a zip bomb
                # before inflating it (a member may not exceed the cell limit x 8 bytes
                # plus its header).
                if info.file_size > max_cells() * 8 + _MAX_HEADER:
                    check_cells(info.file_size // 8, where)
                with z.open(info) as f:
                    arrays[name] = _read_array(f, where)
    except MapError:
        raise
    except (OSError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error,
            NotImplementedError, RuntimeError, ValueError, struct.error) as e:
        # zipfile raises all of these on damaged archives (RuntimeError: encrypted,
        # NotImplementedError: an unknown compression method).
        detail = getattr(e, "strerror", None) or " ".join(str(e).split()) or type(e).__name__
        raise MapError(f"{what}: cannot read .npz (truncated, corrupt or not an npz "
                       f"archive: {detail})") from None
    return arrays


def scalar(arrays: dict[str, Any], key: str, what: str) -> float:
    """``arrays[key]`` as one finite float (a 0-d or 1-element numeric array)."""
    a = np.asarray(arrays[key])
    if a.size != 1 or a.dtype.kind not in _ALLOWED_KINDS:
        raise MapError(f"{what}: {key!r} must be one number, got {a.dtype} of shape {a.shape}")
    v = float(a.reshape(-1)[0])
    if not math.isfinite(v):
        raise MapError(f"{what}: {key!r} must be finite, got {v}")
    return v
