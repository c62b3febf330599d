"""Reading pickles that may hold only numpy arrays (and the dicts, lists and scalars around
them): the TAP-Vid import, Kubric gold pickles and CoTracker's pickled ``.npy`` annotations.

The unpickler resolves only numpy's array reconstruction globals (arrays, dtypes,
``_codecs.encode`` for latin-1 byte strings of protocol-2 files, and ``builtins.dict``, which
the streaming TAP-Vid export calls for its outer dict). Every global a pickle names goes
through ``find_class`` (copyreg extension codes too), so a pickle naming anything else, e.g.
``os.system``, is refused before it can be called. Pure: numpy only.
"""

from __future__ import annotations

import pickle
from typing import IO, Any

import numpy as np


def _latin1(text: object, encoding: object) -> bytes:
    # Protocol <= 2 stores bytes as _codecs.encode(str, "latin1"); nothing else is needed.
    if not isinstance(text, str) or encoding not in ("latin1", "latin-1"):
        raise pickle.UnpicklingError("_codecs.encode is allowed for latin-1 byte strings only")
    return text.encode("latin-1")


def _allowed_globals() -> dict[tuple[str, str], Any]:
    # Taken from the installed numpy, whichever module path (numpy.core before 2.0,
    # numpy._core since) the writer's numpy used.
    sample = np.zeros(1, np.uint8)
    reconstruct = sample.__reduce__()[0]
    frombuffer = sample.__reduce_ex__(5)[0]  # what protocol 5 uses
    allowed: dict[tuple[str, str], Any] = {
        ("numpy", "ndarray"): np.ndarray,
        ("numpy", "dtype"): np.dtype,
        ("_codecs", "encode"): _latin1,
        ("builtins", "dict"): dict,
    }
    for core in ("numpy.core", "numpy._core"):
        allowed[(f"{core}.multiarray", "_reconstruct")] = reconstruct
        allowed[(f"{core}.numeric", "_frombuffer")] = frombuffer
    return allowed


ALLOWED_GLOBALS = _allowed_globals()


class ArraysOnlyUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        try:
            return ALLOWED_GLOBALS[(module, name)]
        except KeyError:
            raise pickle.UnpicklingError(
                f"it refers to {module}.{name}; only numpy arrays are allowed"
            ) from None


def load_arrays_only(f: IO[bytes]) -> object:
    """Unpickle ``f``; raises pickle.UnpicklingError for any global but numpy's array ones (and
    whatever a damaged file raises inside the unpickler)."""
    return ArraysOnlyUnpickler(f).load()
