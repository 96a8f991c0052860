"""Arrow arrays built from their buffers: what pyarrow's own conversion of a numpy array or a
list of Python values gives, for the types a run stores, without that conversion importing
pandas (0.3-0.7 s of a single run's process here; nothing in a job uses pandas otherwise).

A list whose values are not all of one of the types below (or None) goes through
``pa.array``, which gives the same arrays and errors as ``pa.Table.from_pylist`` would.
"""

from __future__ import annotations

import array
from collections.abc import Sequence
from typing import Any

import numpy as np
import pyarrow as pa

#: numpy dtype -> Arrow type of the arrays built from their bytes (bool is bit-packed).
_NUMPY_TYPES = {np.dtype(np.float64): pa.float64(), np.dtype(np.float32): pa.float32(),
                np.dtype(np.int64): pa.int64(), np.dtype(np.int32): pa.int32(),
                np.dtype(np.int8): pa.int8(), np.dtype(np.bool_): pa.bool_()}


def _bits(mask: np.ndarray) -> pa.Buffer:
    """A boolean array as Arrow's bitmap (least significant bit first)."""
    return pa.py_buffer(np.packbits(mask, bitorder="little"))


def array_from_numpy(values: np.ndarray) -> pa.Array:
    """A 1-D numpy array of a type in :data:`_NUMPY_TYPES` as an Arrow array (``pa.array``'s)."""
    data = (_bits(values) if values.dtype == np.bool_
            else pa.py_buffer(np.ascontiguousarray(values)))
    return pa.Array.from_buffers(_NUMPY_TYPES[values.dtype], len(values), [None, data])


def _bitmap(flags: Sequence[bool]) -> pa.Buffer:
    """Arrow's bitmap of a short list of flags (least significant bit first)."""
    bits = sum(1 << i for i, flag in enumerate(flags) if flag)
    return pa.py_buffer(bits.to_bytes((len(flags) + 7) // 8, "little"))


def _kind(value: Any) -> str:
    """The column type a value asks for: "null" for None, "other" for one left to
    ``pa.array`` (e.g. a numpy float32, which it keeps as float32)."""
    if isinstance(value, float):  # the common case first (np.float64 is a float)
        return "float"
    if value is None:
        return "null"
    if isinstance(value, bool | np.bool_):
        return "bool"
    if isinstance(value, int | np.int64):
        return "int"
    return "str" if isinstance(value, str) else "other"


#: The column types built here: (Arrow type, array.array code of its values, their filler).
_FIXED = {"float": (pa.float64(), "d", 0.0), "int": (pa.int64(), "q", 0)}


def array_from_list(values: Sequence[Any]) -> pa.Array:
    """A column of Python values as ``pa.array`` infers it: bools, integers (int64), floats
    or a mix of integers and floats (float64), strings, None as null."""
    kinds = {_kind(v) for v in values}
    has_null = "null" in kinds
    kinds.discard("null")
    if "other" in kinds or (len(kinds) > 1 and kinds != {"int", "float"}):
        return pa.array(values)
    n = len(values)
    if not kinds:
        return pa.nulls(n)
    validity = _bitmap([v is not None for v in values]) if has_null else None
    kind = "float" if "float" in kinds else kinds.pop()
    if kind == "str":
        encoded = [v.encode() if v is not None else b"" for v in values]
        offsets = array.array("i", [0])
        for item in encoded:
            offsets.append(offsets[-1] + len(item))
        buffers = [validity, pa.py_buffer(offsets), pa.py_buffer(b"".join(encoded))]
        return pa.Array.from_buffers(pa.string(), n, buffers)
    if kind == "bool":
        return pa.Array.from_buffers(pa.bool_(), n, [validity, _bitmap(values)])
    arrow_type, code, filler = _FIXED[kind]
    data = array.array(code, [filler if v is None else v for v in values])
    return pa.Array.from_buffers(arrow_type, n, [validity, pa.py_buffer(data)])


def table_from_pylist(rows: Sequence[dict[str, Any]]) -> pa.Table:
    """Rows as ``pa.Table.from_pylist`` builds them: the first row's keys are the columns, a
    key a row lacks is null there."""
    names = list(rows[0]) if rows else []
    return pa.Table.from_arrays([array_from_list([row.get(name) for row in rows])
                                 for name in names], names=names)
