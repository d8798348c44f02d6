"""Result objects: a command's JSON object with attribute access and NumPy arrays.

Every result holds the exact JSON text the command-line tool prints with ``--json``
(``Result.json``) and the object parsed from it (``Result.to_dict()``). Attribute access
converts on the way out, never in place:

- a list of numbers becomes a float64 NumPy array (``null`` entries become NaN), a list of
  integers an int64 array, a list of booleans a bool array; an empty list an empty float64
  array (complex128 under an eigenvalue key); a list of strings stays a list;
- a list of equal-length number lists becomes a 2-D float64 array; under a key naming
  eigenvalues (``eigenvalues``, ``zero_eigenvalues``) a list of ``[re, im]`` pairs becomes a
  complex128 array;
- a list of objects becomes a :class:`Table` whose columns are arrays by the same rules;
- an object becomes a nested :class:`Result`.

A name that is not a key of the object but a column of exactly one of its tables reads that
column: ``screw.stiffness(freqs=[100.0], amplitude=16e3).k`` is the ``k`` column of
``points``. Units are SI throughout (m, N, N/m, Hz, s, rad), as in the JSON.
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterator, List, Optional

import numpy as np

_COMPLEX_KEYS = ("eigenvalues",)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _column(values: List[Any], key: str = "") -> Any:
    """A list as NumPy where its entries allow it (module rules), else the list itself."""
    if not values:
        # An empty list: an empty array, complex under an eigenvalue key, float64 otherwise
        # (what a list of strings would be when it has entries cannot be told from none).
        if any(key.endswith(k) for k in _COMPLEX_KEYS):
            return np.zeros(0, dtype=np.complex128)
        return np.zeros(0, dtype=np.float64)
    if all(isinstance(v, bool) for v in values):
        return np.array(values, dtype=bool)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int64)
    if all(v is None or _is_number(v) for v in values) and any(v is not None for v in values):
        return np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
    if all(isinstance(v, list) and all(_is_number(x) for x in v) for v in values):
        widths = {len(v) for v in values}
        if len(widths) == 1:
            a = np.array(values, dtype=np.float64)
            if any(key.endswith(k) for k in _COMPLEX_KEYS) and a.ndim == 2 and a.shape[1] == 2:
                return a[:, 0] + 1j * a[:, 1]
            return a
    if all(isinstance(v, dict) for v in values):
        return Table(values)
    return list(values)


def _convert(key: str, v: Any) -> Any:
    if isinstance(v, dict):
        return Result(v)
    if isinstance(v, list):
        return _column(v, key)
    return v


class Table:
    """A list of JSON objects (one per point, thread, roller, draw ...) read by column.

    ``table.k`` (or ``table["k"]``) is the column ``k`` as a NumPy array; ``table[3]`` the
    fourth row as a plain dict; ``len(table)`` the row count; ``table.columns`` the keys in
    the order of the first row.
    """

    def __init__(self, rows: List[Dict[str, Any]]):
        self._rows = rows

    @property
    def columns(self) -> List[str]:
        seen: List[str] = []
        for r in self._rows:
            for k in r:
                if k not in seen:
                    seen.append(k)
        return seen

    def column(self, name: str) -> Any:
        if not any(name in r for r in self._rows):
            raise KeyError(name)
        return _column([r.get(name) for r in self._rows], name)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self.column(name)
        except KeyError:
            raise AttributeError(f"no column {name!r} (columns: {', '.join(self.columns)})") from None

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str):
            return self.column(key)
        return self._rows[key]

    def __len__(self) -> int:
        return len(self._rows)

    def __iter__(self) -> Iterator[Dict[str, Any]]:
        return iter(self._rows)

    def to_list(self) -> List[Dict[str, Any]]:
        """The rows as plain dicts (the JSON's own values)."""
        return [dict(r) for r in self._rows]

    def to_dataframe(self) -> Any:
        """The rows as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self._rows, columns=self.columns)

    def __repr__(self) -> str:
        return f"Table({len(self._rows)} rows: {', '.join(self.columns)})"


class Result:
    """A command's JSON object (see the module docstring for the conversions)."""

    def __init__(self, data: Dict[str, Any], text: Optional[str] = None):
        self._data = data
        self._text = text

    @classmethod
    def from_json(cls, text: str) -> "Result":
        return cls(json.loads(text), text)

    @property
    def json(self) -> Optional[str]:
        """The JSON text as the command-line tool printed it (top-level results only)."""
        return self._text

    def keys(self) -> List[str]:
        return list(self._data)

    def to_dict(self) -> Dict[str, Any]:
        """The object as plain Python values, exactly as parsed from the JSON."""
        return json.loads(json.dumps(self._data))

    def _tables_with(self, name: str) -> List[str]:
        return [
            k
            for k, v in self._data.items()
            if isinstance(v, list) and v and all(isinstance(r, dict) for r in v)
            and any(name in r for r in v)
        ]

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._data:
            return _convert(name, self._data[name])
        tables = self._tables_with(name)
        if len(tables) == 1:
            return Table(self._data[tables[0]]).column(name)
        if tables:
            raise AttributeError(f"{name!r} is a column of several tables ({', '.join(tables)}): read it from one")
        raise AttributeError(f"no key {name!r} (keys: {', '.join(self._data)})")

    def __getitem__(self, key: str) -> Any:
        return _convert(key, self._data[key])

    def __contains__(self, key: object) -> bool:
        return key in self._data

    def __dir__(self) -> List[str]:
        return sorted(set(list(super().__dir__()) + list(self._data)))

    def to_dataframe(self, table: Optional[str] = None) -> Any:
        """A table of the result as a pandas DataFrame: ``table`` names it (a key whose value
        is a list of objects); by default the one with the most rows (``points`` of
        ``stiffness``, ``threads`` of ``loads``, ``grades`` of a robust grade table ...; the
        first in key order among equals). pandas must be installed."""
        names = [
            k for k, v in self._data.items()
            if isinstance(v, list) and v and all(isinstance(r, dict) for r in v)
        ]
        if table is None:
            if not names:
                raise ValueError("this result has no table (no list of objects)")
            table = max(names, key=lambda k: len(self._data[k]))
        v = self._data.get(table)
        if not (isinstance(v, list) and all(isinstance(r, dict) for r in v)):
            raise ValueError(f"{table!r} is not a table of this result (tables: {', '.join(names)})")
        return Table(v).to_dataframe()

    def __repr__(self) -> str:
        keys = ", ".join(list(self._data)[:12])
        more = "" if len(self._data) <= 12 else f", ... ({len(self._data)} keys)"
        return f"Result({keys}{more})"


class StiffnessResult(Result):
    """``stiffness``: the columns of ``points`` (``f`` Hz, ``k``, ``k_elastic``, ``k_pp`` N/m,
    ``phase`` rad, ``converged``, ``cycles``, ``steps``) read from the top level."""


class LineariseResult(Result):
    """``linearise``: ``eigenvalues`` (1/s) as a complex array, ``modes`` (Hz), the static
    stiffness (N/m)."""


class LoadsResult(Result):
    """``loads``: per-thread (``threads``) and per-roller (``rollers``) axial loads (N)."""
