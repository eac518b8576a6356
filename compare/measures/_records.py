"""Records: dataclasses written as JSON objects and read back.

:class:`Record` gives a dataclass ``to_dict`` (its fields in their order, a
nested record as its own ``to_dict``, a tuple as a list, NaN kept) and
``from_dict``, the inverse on the strict-JSON text :func:`dem.strict_json`
writes, where a NaN is null: a float field read as null is NaN again.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import fields
from typing import Any, ClassVar, Self

#: field types whose null in strict JSON is a NaN
_FLOATS = ("float", "float | None")


def _plain(v: Any) -> Any:
    """A field value as JSON data: a record by its ``to_dict``, tuples as lists."""
    if isinstance(v, Record):
        return v.to_dict()
    if isinstance(v, (tuple, list)):
        return [_plain(x) for x in v]
    return v


def nan_floats(v: Any) -> Any:
    """Nested lists of numbers read from strict JSON as tuples, null → NaN."""
    if isinstance(v, (list, tuple)):
        return tuple(nan_floats(x) for x in v)
    return math.nan if v is None else v


class Record:
    """A dataclass written as a JSON object (module text).  A subclass names
    in ``_OMIT_NONE`` the entries written only when not None (absent, they
    read back as the field's default) and returns from :meth:`_readers` the
    readers of its nested values."""

    _OMIT_NONE: ClassVar[tuple[str, ...]] = ()
    __dataclass_fields__: ClassVar[dict[str, Any]]  # each subclass is a dataclass

    @classmethod
    def _readers(cls) -> dict[str, Callable[[Any], Any]]:
        """{field: the reader of its JSON value} of the nested values."""
        return {}

    def to_dict(self) -> dict:
        """The fields in their order (JSON; NaN kept, written null by :func:`dem.strict_json`)."""
        return {f.name: _plain(getattr(self, f.name)) for f in fields(self)
                if not (f.name in self._OMIT_NONE and getattr(self, f.name) is None)}

    @classmethod
    def from_dict(cls, d: dict) -> Self:
        """Inverse of :meth:`to_dict` on its strict-JSON text: the fields
        present in ``d`` (the others take their defaults), a nested one
        through its reader, a float read as null NaN."""
        readers = cls._readers()

        def value(f, v):
            if f.name in readers:
                return readers[f.name](v)
            return math.nan if v is None and f.type in _FLOATS else v
        return cls(**{f.name: value(f, d[f.name]) for f in fields(cls)
                      if f.name in d})
