"""Arrow arrays built from their buffers: what pyarrow's own conversion of a numpy array or a
list of Python values gives, for the types a run stores, without that conversion importing
pandas (0.3-0.7 s of a single run's process here; nothing in a job uses pandas otherwise).

A list whose values are not all of one of the types below (or None) goes through
``pa.array``, which gives the same arrays and errors as ``pa.Table.from_pylist`` would.
"""

from __future__ import annotations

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


def array_from_numpy(values: np.ndarray, valid: np.ndarray | None = None) -> pa.Array:
    """A 1-D numpy array of a type in :data:`_NUMPY_TYPES` as an Arrow array (``pa.array``'s),
    its entries null where ``valid`` is False."""
    arrow_type = _NUMPY_TYPES[values.dtype]
    data = (_bits(values) if values.dtype == np.bool_
            else pa.py_buffer(np.ascontiguousarray(values)))
    validity = None if valid is None or valid.all() else _bits(valid)
    return pa.Array.from_buffers(arrow_type, len(values), [validity, data],
                                 null_count=-1 if validity is not None else 0)


def _strings(values: Sequence[str | None], valid: np.ndarray) -> pa.Array:
    encoded = [v.encode() if v is not None else b"" for v in values]
    offsets = np.zeros(len(encoded) + 1, dtype=np.int32)
    np.cumsum([len(b) for b in encoded], out=offsets[1:])
    validity = None if valid.all() else _bits(valid)
    return pa.Array.from_buffers(pa.string(), len(encoded),
                                 [validity, pa.py_buffer(offsets), pa.py_buffer(b"".join(encoded))],
                                 null_count=-1 if validity is not None else 0)


def _kind(value: Any) -> str | None:
    """The column type a value asks for (None: one left to ``pa.array``, e.g. a numpy
    float32, which it keeps as float32)."""
    if isinstance(value, bool | np.bool_):
        return "bool"
    if isinstance(value, int | np.int64):
        return "int"
    if isinstance(value, float):  # np.float64 too
        return "float"
    return "str" if isinstance(value, str) else None


def array_from_list(values: Sequence[Any]) -> pa.Array:
    """A column of Python values as ``pa.array`` infers it: bools, integers (int64), floats
    or a mix of integers and floats (float64), strings, None as null."""
    valid = np.array([v is not None for v in values], dtype=bool)
    kinds = {_kind(v) for v in values if v is not None}
    if None in kinds:
        return pa.array(values)
    if not kinds:
        return pa.nulls(len(values))
    if kinds == {"str"}:
        return _strings(values, valid)
    if kinds == {"bool"}:
        return array_from_numpy(np.array([bool(v) for v in values], dtype=bool), valid)
    if kinds == {"int"}:
        return array_from_numpy(np.array([v if v is not None else 0 for v in values],
                                         dtype=np.int64), valid)
    if kinds <= {"int", "float"}:
        return array_from_numpy(np.array([v if v is not None else 0.0 for v in values],
                                         dtype=np.float64), valid)
    return pa.array(values)


def table_from_pylist(rows: Sequence[dict[str, Any]]) -> pa.Table:
    """Rows as ``pa.Table.from_pylist`` builds them: the first row's keys are the columns, a
    key a row lacks is null there."""
    names = list(rows[0]) if rows else []
    return pa.Table.from_arrays([array_from_list([row.get(name) for row in rows])
                                 for name in names], names=names)
