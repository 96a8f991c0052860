"""The .tir reader: format details, and malformed files failing with file, line and key."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import BOOK, DEVBOT

from lsd_core.tyre import MagicFormula, TirFileError, read_tir


def write(tmp_path: Path, text: str, name: str = "t.tir", newline: str = "\n") -> Path:
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode("latin-1"))
    return path


def edited(source: Path, old: str, new: str) -> str:
    text = source.read_text()
    assert old in text
    return text.replace(old, new, 1)


def test_format_details(tmp_path):
    path = write(tmp_path, (
        "[MDI_HEADER]\n"
        "FILE_TYPE  =  'tir'   $ quoted string with trailing comment\n"
        "$------------------------------------ a comment line\n"
        "! another comment line\n"
        "[UNITS]\n"
        "MASS = 'kg'\n"
        "[INERTIA]\n"
        "MASS = 9.3 $ the tyre's mass, not a unit\n"
        "[SHAPE]\n"
        "{radial width}\n"
        " 1.0 0.0\n"
        "[MODEL]\n"
        "FITTYP = 61$no space before the comment\n"
        "comment_key = 'a $ inside quotes'\n"
    ), newline="\r\n")
    values, lines = read_tir(path)
    assert values["FILE_TYPE"] == "tir"
    assert values["UNITS.MASS"] == "kg" and values["MASS"] == 9.3
    assert values["FITTYP"] == 61.0 and lines["FITTYP"] == 13
    assert values["COMMENT_KEY"] == "a $ inside quotes"


@pytest.mark.parametrize("path", [DEVBOT, BOOK])
def test_shipped_files_load_with_source_and_version(path):
    tyre = MagicFormula.from_tir(path)
    assert (1.0 if "MF61" in path.name else 0.0) == tyre.coefficients.MF61
    text = path.read_text()
    assert "Apache-2.0" in text or "CC-BY-SA-4.0" in text  # licence line kept


def test_crlf_file_gives_same_coefficients(tmp_path):
    crlf = write(tmp_path, BOOK.read_text(), newline="\r\n")
    assert MagicFormula.from_tir(crlf).coefficients == MagicFormula.from_tir(BOOK).coefficients


@pytest.mark.parametrize(("old", "new", "message"), [
    ("FITTYP = 61", "FITTYP = 62", r"t.tir:\d+: FITTYP=62: unsupported"),
    ("PDY1 = -0.99", "PDY1 = -0.99x", r"t.tir:\d+: PDY1: non-numeric value '-0.99x'"),
    ("PKY4 = 2.0\n", "", r"t.tir: missing key PKY4"),
    ("LENGTH = 'meter'", "LENGTH = 'mm'", r"t.tir:\d+: LENGTH='mm': only SI units"),
    ("FNOMIN = 4000.0", "FNOMIN = 0.0", r"t.tir:\d+: FNOMIN=0: must be > 0"),
    ("PCX1 = 1.685", "PCX1 1.685", r"t.tir:\d+: cannot parse line 'PCX1 1.685'"),
    ("QSY1 = 0.01", "QSY1 = 0.01\nQSY1 = 0.02", r"t.tir:\d+: QSY1: 0.02 contradicts 0.01"),
])
def test_malformed_files_name_file_line_and_key(tmp_path, old, new, message):
    path = write(tmp_path, edited(BOOK, old, new))
    with pytest.raises(TirFileError, match=message):
        MagicFormula.from_tir(path)


def test_missing_fittyp(tmp_path):
    path = write(tmp_path, edited(DEVBOT, "FITTYP = 6 $MF5.2 (mfeval accepts 6 or 21 for MF5.2)",
                                  ""))
    with pytest.raises(TirFileError, match="missing key FITTYP"):
        MagicFormula.from_tir(path)


def test_mf52_file_need_not_list_mf61_keys(tmp_path):
    text = edited(DEVBOT, "PKY4 = 2.0\n", "").replace("PPX1 = 0.0\n", "")
    assert MagicFormula.from_tir(write(tmp_path, text)).coefficients.MF61 == 0.0


def test_missing_scaling_factor_defaults_to_one(tmp_path):
    path = write(tmp_path, edited(BOOK, "LKY = 1.0\n", ""))
    assert MagicFormula.from_tir(path).coefficients.LKY == 1.0
