"""The study table: one CSV row per run, written as runs finish, with the spec as JSON beside it.

``<table>.csv`` holds ``run`` (the point's index in the spec), the varied parameters, ``status``
(``ok`` or ``error``), ``error`` and the metric columns; ``<table>.json`` holds the spec. A study
started again on the same table with the same spec skips the runs already in it (resume); a different
spec is refused. Rows are appended and flushed per finished batch, so an interrupted study loses at
most the batches in flight; a torn last line (the process killed mid-write) is dropped on resume.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any


class SweepError(ValueError):
    """A study cannot start (bad output path, a different study in the table); one line for the user."""


def spec_path(table: Path) -> Path:
    """The spec file beside the table: ``study.csv`` -> ``study.json``."""
    return table.with_suffix(".json")


def check_output(table: Path) -> None:
    """The table's folder must exist, the path must not be a folder, and both files must be writable."""
    if table.is_dir():
        raise SweepError(f"{table} is a directory; give the table's file name (e.g. {table / 'study.csv'})")
    if table.suffix.lower() != ".csv":
        raise SweepError(f"{table}: the table must be a .csv file")
    parent = table.parent
    if not parent.is_dir():
        raise SweepError(f"{table}: folder {parent} does not exist")
    for path in (table, spec_path(table)):
        if path.is_dir():
            raise SweepError(f"{path} is a directory")
        if path.exists() and not os.access(path, os.W_OK):
            raise SweepError(f"{path} is not writable")
    if not os.access(parent, os.W_OK):
        raise SweepError(f"{table}: folder {parent} is not writable")


def cell(value: Any) -> str:
    """CSV text of a value: '' for None, true/false, repr of floats (exact), JSON for lists."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return str(value)


def parse_cell(text: str) -> Any:
    """Inverse of :func:`cell` (numbers, booleans, JSON lists; anything else stays text)."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text[0] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class Table:
    """The CSV of one study, opened for appending rows (:meth:`open` checks or writes the spec)."""

    def __init__(self, path: Path, columns: Sequence[str]):
        self.path = path
        self.columns = list(columns)
        self._file: io.TextIOWrapper | None = None
        self._writer: csv.DictWriter | None = None

    def open(self, spec_doc: Mapping[str, Any]) -> dict[int, dict[str, str]]:
        """Start or resume: the rows already written (raw text, by run index)."""
        check_output(self.path)
        sp = spec_path(self.path)
        done: dict[int, dict[str, str]] = {}
        doc = json.loads(json.dumps(spec_doc))
        if sp.exists():
            try:
                old = json.loads(sp.read_text())
            except ValueError:
                raise SweepError(f"{sp} is not a study spec (invalid JSON); choose another table") from None
            if old != doc:
                raise SweepError(
                    f"{sp} holds a different study ({_first_difference(old, doc)}); "
                    "use another table path, or remove both files to start over"
                )
            if self.path.exists():
                done = self._read_rows()
        elif self.path.exists() and self.path.stat().st_size > 0:
            raise SweepError(f"{self.path} exists without its spec {sp.name}; use another table path")
        new = not self.path.exists() or self.path.stat().st_size == 0
        try:
            if not sp.exists():
                sp.write_text(json.dumps(doc, indent=1) + "\n")
            self._file = open(self.path, "a", newline="")  # noqa: SIM115 (kept open for the study)
        except OSError as exc:
            raise SweepError(f"cannot write {exc.filename or self.path}: {exc.strerror}") from None
        self._writer = csv.DictWriter(self._file, self.columns, lineterminator="\n")
        if new:
            self._writer.writeheader()
            self._file.flush()
        return done

    def _read_rows(self) -> dict[int, dict[str, str]]:
        text = self.path.read_text()
        if text and not text.endswith("\n"):  # torn last line: the process died mid-write
            text = text[: text.rfind("\n") + 1]
            self.path.write_text(text)
        reader = csv.DictReader(io.StringIO(text))
        if reader.fieldnames is not None and list(reader.fieldnames) != self.columns:
            raise SweepError(f"{self.path}: its columns differ from this study's; use another table path")
        return {int(r["run"]): r for r in reader}

    def append(self, rows: Iterable[Mapping[str, Any]]) -> None:
        assert self._writer is not None and self._file is not None
        for row in rows:
            self._writer.writerow({c: cell(row.get(c)) for c in self.columns})
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def rewrite_sorted(self, rows: Mapping[int, Mapping[str, Any]]) -> None:
        """Rewrite the complete table in run order (atomically, through a temporary file)."""
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as fh:
            writer = csv.DictWriter(fh, self.columns, lineterminator="\n")
            writer.writeheader()
            for i in sorted(rows):
                writer.writerow({c: v if isinstance(v, str) else cell(v) for c, v in rows[i].items()})
        os.replace(tmp, self.path)


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a study table with typed values (:func:`parse_cell`)."""
    with open(path, newline="") as fh:
        return [{k: parse_cell(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def _first_difference(old: Any, new: Any, where: str = "") -> str:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new), key=str):
            if old.get(key) != new.get(key):
                return _first_difference(old.get(key), new.get(key), f"{where}.{key}" if where else str(key))
    return f"{where or 'spec'}: {json.dumps(old)[:60]} there, {json.dumps(new)[:60]} now"
