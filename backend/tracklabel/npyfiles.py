"""Reading ``.npy`` and ``.npz`` files someone else wrote, without trusting their headers.

An ``.npy`` header declares a shape, and ``np.load`` allocates it before reading: a 200-byte
file declaring ``(10**9, 6, 4)`` asks for 89 GB (a MemoryError, or worse, memory the machine
then lacks). An ``.npz`` is a zip, so a small file can also expand to any size. So every array
is measured from its header first: it must fit in the bytes the file really holds, in
``max_bytes``, and hold no Python objects (``allow_pickle`` stays off). Pure: numpy only.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import NDArray

# One array file's arrays, decoded: far above any annotation file or MOVi clip (MOVi-E: 4.7 MB
# of frames), far below what a crafted header asks for.
MAX_ARRAY_BYTES = 4 * 1024**3


class ArrayFileError(ValueError):
    """The file cannot be read as the arrays it claims to hold; the message says why."""


def _header(f: IO[bytes], name: str) -> tuple[tuple[int, ...], np.dtype[Any]]:
    try:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, _fortran, dtype = np.lib.format.read_array_header_1_0(f)
        else:
            shape, _fortran, dtype = np.lib.format.read_array_header_2_0(f)
    except (ValueError, OSError, EOFError, SyntaxError) as exc:
        raise ArrayFileError(f"{name} is not a .npy array ({exc})") from exc
    return tuple(int(n) for n in shape), dtype


def _check(
    shape: tuple[int, ...], dtype: np.dtype[Any], available: int, name: str, limit: int
) -> None:
    if dtype.hasobject:
        raise ArrayFileError(f"{name} holds Python objects ({dtype}), not numbers")
    declared = math.prod(shape) * dtype.itemsize
    if declared > limit:
        raise ArrayFileError(
            f"{name} declares a {dtype} array of shape {shape}: {declared / 1e9:.1f} GB, "
            f"more than the {limit / 1e9:.1f} GB an array may take"
        )
    if declared > available:
        raise ArrayFileError(
            f"{name} declares shape {shape} ({declared} bytes) but holds only {available} bytes "
            "of data (truncated or a forged header)"
        )


def load_npy(path: Path, max_bytes: int | None = None) -> NDArray[Any]:
    """The array in an ``.npy`` file, checked from its header before anything is allocated;
    ``max_bytes`` defaults to MAX_ARRAY_BYTES."""
    max_bytes = MAX_ARRAY_BYTES if max_bytes is None else max_bytes
    try:
        with path.open("rb") as f:
            shape, dtype = _header(f, path.name)
            _check(shape, dtype, path.stat().st_size - f.tell(), path.name, max_bytes)
        array: NDArray[Any] = np.load(path, allow_pickle=False)
        return array
    except OSError as exc:
        raise ArrayFileError(f"cannot read {path.name}: {exc.strerror or exc}") from exc
    except ValueError as exc:
        if isinstance(exc, ArrayFileError):
            raise
        raise ArrayFileError(f"cannot read {path.name}: {exc}") from exc


def load_npz(path: Path, max_bytes: int | None = None) -> dict[str, NDArray[Any]]:
    """Every array of an ``.npz``, each member checked from the zip directory and its ``.npy``
    header before it is decompressed; together they may take ``max_bytes`` (MAX_ARRAY_BYTES)."""
    max_bytes = MAX_ARRAY_BYTES if max_bytes is None else max_bytes
    try:
        with zipfile.ZipFile(path) as zf:
            infos = [i for i in zf.infolist() if not i.is_dir()]
            total = sum(i.file_size for i in infos)
            if total > max_bytes:
                raise ArrayFileError(
                    f"{path.name} expands to {total / 1e9:.1f} GB, more than the "
                    f"{max_bytes / 1e9:.1f} GB its arrays may take"
                )
            for info in infos:
                with zf.open(info) as f:
                    shape, dtype = _header(f, f"{path.name}:{info.filename}")
                    header_bytes = f.tell()
                _check(
                    shape,
                    dtype,
                    info.file_size - header_bytes,
                    f"{path.name}:{info.filename}",
                    max_bytes,
                )
        with np.load(path, allow_pickle=False) as npz:
            return {key: npz[key] for key in npz.files}
    except (zipfile.BadZipFile, EOFError) as exc:
        raise ArrayFileError(f"cannot read {path.name}: not a readable .npz ({exc})") from exc
    except OSError as exc:
        raise ArrayFileError(f"cannot read {path.name}: {exc.strerror or exc}") from exc
    except ValueError as exc:
        if isinstance(exc, ArrayFileError):
            raise
        raise ArrayFileError(f"cannot read {path.name}: {exc}") from exc
