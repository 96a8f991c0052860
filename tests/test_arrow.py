"""The Arrow arrays built from their buffers (pipeline/job/arrow.py) store as pyarrow's own
conversion does: the same types, nulls and Parquet bytes."""

from __future__ import annotations

import math

import numpy as np
import pyarrow as pa
import pytest

from pipeline.job.arrow import array_from_list, array_from_numpy, table_from_pylist
from pipeline.job.storage import parquet_bytes

#: Columns of twelve rows (a bitmap longer than a byte), a null in the middle of some.
COLUMNS = {name: values * 3 for name, values in {
    "floats": [1.5, math.nan, -0.0, 1e300],
    "floats and none": [None, 2.5, None, 3.0],
    "ints": [0, -7, 2**62, 3],
    "ints and floats": [1, 2.5, None, 4],
    "numpy scalars": [np.float64(1.25), np.int64(3), 0.5, 7],
    "bools": [True, False, None, True],
    "text": ["ok", "", None, "naïve – ∆"],
    "none": [None, None, None, None],
    "float32": [np.float32(1.5), np.float32(2.0), None, np.float32(0.25)],
}.items()}


@pytest.mark.parametrize("name", COLUMNS)
def test_a_list_is_the_array_pyarrow_infers(name):
    values = COLUMNS[name]
    built, expected = array_from_list(values), pa.array(values)
    assert built.type == expected.type and built.null_count == expected.null_count
    assert parquet_bytes(pa.table({"c": built})) == parquet_bytes(pa.table({"c": expected}))


def test_rows_are_the_table_from_pylist():
    rows = [dict(zip(COLUMNS, column, strict=True)) for column in zip(*COLUMNS.values(),
                                                                        strict=True)]
    rows[2].pop("text")  # a key a later row lacks is null there
    rows[3]["extra"] = 1  # and one only a later row has is not a column
    built, expected = table_from_pylist(rows), pa.Table.from_pylist(rows)
    assert built.schema == expected.schema
    assert parquet_bytes(built) == parquet_bytes(expected)
    assert table_from_pylist([]).num_columns == 0


@pytest.mark.parametrize("values", [
    np.linspace(0.0, 1.0, 17), np.arange(40.0).reshape(8, 5)[:, 2],
    np.array([True, False, True] * 7), np.arange(-9, 9, dtype=np.int8)])
def test_a_numpy_array_is_the_array_pyarrow_converts(values):
    """Contiguous or a strided column of a 2-D log, floating point, bit-packed bools, int8."""
    built, expected = array_from_numpy(values), pa.array(values)
    assert built.type == expected.type and built.to_pylist() == expected.to_pylist()
    assert parquet_bytes(pa.table({"c": built})) == parquet_bytes(pa.table({"c": expected}))
