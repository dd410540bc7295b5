"""Checks of the input that enters mc_gym: one mechanism for every boundary.

Files (scenes, plans), task keywords and config dataclasses are read through a
:class:`FieldReader`, which checks each field where it enters (type, shape,
finiteness, range, known names) and raises the boundary's :class:`McGymError`
subclass with a message ``FILE: FIELD: what is wrong, got VALUE``, suggesting the
accepted names where there are some. Typed fields are checked against their type
hints (:meth:`FieldReader.typed`): a config dataclass calls :func:`check_fields` in
its ``__post_init__``, a scenario generator's keyword arguments are checked against
its signature. Ranges ride on the hints as :class:`Bounds` (``Annotated``), e.g.
:data:`PositiveFloat`.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import functools
import math
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Annotated, Any, Union

import numpy as np

from mc_gym.exceptions import McGymError

__all__ = [
    "COUNT",
    "INCREASING",
    "NON_NEGATIVE",
    "ORDERED",
    "POSITIVE",
    "Bounds",
    "Count",
    "CountRange",
    "FieldReader",
    "NonNegativeFloat",
    "NonNegativeInt",
    "OneOf",
    "PositiveFloat",
    "PositiveInt",
    "PositiveRange",
    "Range",
    "argument_type",
    "check_fields",
    "closest",
    "join",
    "keyword_hints",
    "suggest",
]


@dataclass(frozen=True)
class Bounds:
    """A range a number (or each number of a tuple) must lie in; None: unbounded."""

    low: float | None = None
    high: float | None = None
    strict: bool = False  # low itself excluded

    def violation(self, number: float) -> str:
        """What is wrong with ``number`` (empty when it lies in the range)."""
        if self.low is not None and (number <= self.low if self.strict else number < self.low):
            return f"must be {'>' if self.strict else '>='} {self.low:g}"
        if self.high is not None and number > self.high:
            return f"must be <= {self.high:g}"
        return ""


POSITIVE = Bounds(0.0, strict=True)
NON_NEGATIVE = Bounds(0.0)


@dataclass(frozen=True)
class _Ordered:
    """Marks a pair (low, high) of bounds: low <= high (low < high when ``strict``)."""

    strict: bool = False


ORDERED = _Ordered()
INCREASING = _Ordered(strict=True)


@dataclass(frozen=True)
class OneOf:
    """The names a string may take: given, or returned by a function (looked up at
    check time, e.g. the installed QP solvers)."""

    choices: tuple[str, ...] | Callable[[], Iterable[str]]

    def names(self) -> tuple[str, ...]:
        """The accepted names."""
        return self.choices if isinstance(self.choices, tuple) else tuple(self.choices())


PositiveFloat = Annotated[float, POSITIVE]
NonNegativeFloat = Annotated[float, NON_NEGATIVE]
PositiveInt = Annotated[int, POSITIVE]
NonNegativeInt = Annotated[int, NON_NEGATIVE]
# Scene geometry stays within a kilometre: coal's convex hulls crash on slabs 1e7 m long.
EXTENT = Bounds(-1e3, 1e3)  # a coordinate [m]
LENGTH = Bounds(0.0, 1e3, strict=True)  # a size [m]
Length = Annotated[float, LENGTH]
Distance = Annotated[float, Bounds(0.0, 1e3)]
Range = Annotated[tuple[float, float], ORDERED, Bounds(0.0, 1e3)]
"""Bounds (low, high) of a uniform draw [m], low <= high, both in [0, 1 km]."""
PositiveRange = Annotated[tuple[float, float], ORDERED, LENGTH]
COUNT = Bounds(1, 100)  # how many of a scene's repeated parts (steps, rungs, ...)
Count = Annotated[int, COUNT]
CountRange = Annotated[tuple[int, int], ORDERED, COUNT]


def join(where: str, key: str | int) -> str:
    """The path of a field inside ``where``: ``a.b`` or ``a[3]``."""
    if isinstance(key, int):
        return f"{where}[{key}]"
    return f"{where}.{key}" if where else key


def closest(value: Any, accepted: Iterable[str]) -> str:
    """``; did you mean 'x'?`` when an accepted name is close to ``value``, else empty."""
    names = sorted(accepted)
    close = difflib.get_close_matches(value, names, n=1) if isinstance(value, str) else []
    return f"; did you mean {close[0]!r}?" if close else ""


def suggest(value: Any, accepted: Iterable[str]) -> str:
    """``; did you mean 'x'? (accepted: ...)`` for an unknown name among ``accepted``
    (the question only when a name is close)."""
    names = sorted(accepted)
    return f"{closest(value, names)} (accepted: {', '.join(names)})"


class FieldReader:
    """Field access on parsed input that names the source and the field in every error.

    Args:
        error: the :class:`McGymError` subclass raised.
        source: the file read (empty for keywords).
    """

    def __init__(self, error: type[McGymError], source: str = "") -> None:
        self.error_class = error
        self.source = source

    def error(self, where: str, message: str) -> McGymError:
        """The error ``SOURCE: WHERE: MESSAGE``."""
        head = f"{self.source}: " if self.source else ""
        return self.error_class(f"{head}{where or 'file'}: {message}")

    # --- containers ---------------------------------------------------------------

    def mapping(self, value: Any, where: str, accepted: Iterable[str] | None = None) -> dict:
        """A mapping with string keys, each among ``accepted`` when given."""
        if not isinstance(value, Mapping):
            raise self.error(where, f"must be a mapping, got {value!r}")
        for key in value:
            if not isinstance(key, str):
                raise self.error(where, f"keys must be names, got {key!r}")
            if accepted is not None and key not in accepted:
                raise self.error(join(where, key), "unknown field" + suggest(key, accepted))
        return dict(value)

    def get(self, mapping: Any, key: str, where: str, default: Any = ...) -> Any:
        """``mapping[key]``; a missing key is ``default`` or, without one, an error."""
        mapping = self.mapping(mapping, where)
        if key not in mapping:
            if default is ...:
                raise self.error(join(where, key), "missing field")
            return default
        return mapping[key]

    def items(self, value: Any, where: str, non_empty: bool = False) -> list:
        """A list (or tuple), non-empty when asked."""
        if not isinstance(value, list | tuple):
            raise self.error(where, f"must be a list, got {value!r}")
        if non_empty and not value:
            raise self.error(where, "must not be empty")
        return list(value)

    # --- scalars ------------------------------------------------------------------

    def text(self, value: Any, where: str) -> str:
        """A non-empty string."""
        if not isinstance(value, str) or not value:
            raise self.error(where, f"must be a non-empty string, got {value!r}")
        return value

    def name(self, value: Any, accepted: Iterable[str], where: str, what: str) -> str:
        """One of the ``accepted`` names (``what`` says of what: "surface", ...)."""
        names = set(accepted)
        if not isinstance(value, str) or value not in names:
            raise self.error(where, f"unknown {what} {value!r}" + suggest(value, names))
        return value

    def names(
        self, value: Any, accepted: Iterable[str], where: str, what: str, non_empty: bool = True
    ) -> tuple[str, ...]:
        """A list of distinct ``accepted`` names."""
        names = set(accepted)
        chosen = [
            self.name(v, names, join(where, i), what)
            for i, v in enumerate(self.items(value, where, non_empty))
        ]
        if len(set(chosen)) != len(chosen):
            raise self.error(where, f"names a {what} twice: {chosen}")
        return tuple(chosen)

    def number(self, value: Any, where: str, bounds: Bounds | None = None) -> float:
        """A finite real number (not a boolean) within ``bounds``."""
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise self.error(where, f"must be a number, got {value!r}")
        number = float(value)
        if not math.isfinite(number):
            raise self.error(where, f"must be finite, got {value!r}")
        problem = bounds.violation(number) if bounds else ""
        if problem:
            raise self.error(where, f"{problem}, got {value!r}")
        return number

    def integer(self, value: Any, where: str, bounds: Bounds | None = None) -> int:
        """An integer (not a boolean) within ``bounds``."""
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise self.error(where, f"must be an integer, got {value!r}")
        problem = bounds.violation(float(value)) if bounds else ""
        if problem:
            raise self.error(where, f"{problem}, got {value!r}")
        return int(value)

    def flag(self, value: Any, where: str) -> bool:
        """A boolean."""
        if not isinstance(value, bool | np.bool_):
            raise self.error(where, f"must be true or false, got {value!r}")
        return bool(value)

    def vector(self, value: Any, size: int, where: str, bounds: Bounds | None = None) -> np.ndarray:
        """``size`` finite numbers."""
        if not isinstance(value, list | tuple | np.ndarray) or len(value) != size:
            raise self.error(where, f"must be {size} finite numbers, got {value!r}")
        return np.array([self.number(v, join(where, i), bounds) for i, v in enumerate(value)])

    def points(
        self, value: Any, where: str, minimum: int = 3, bounds: Bounds | None = None
    ) -> np.ndarray:
        """At least ``minimum`` points of 3 finite coordinates, as an (N, 3) array."""
        points = self.items(value, where)
        if len(points) < minimum:
            raise self.error(where, f"must list at least {minimum} points, got {value!r}")
        return np.array([self.vector(p, 3, join(where, i), bounds) for i, p in enumerate(points)])

    # --- by type hint -------------------------------------------------------------

    def typed(self, value: Any, hint: Any, where: str) -> Any:
        """``value`` checked against a type hint (and converted: lists to tuples, a
        mapping to a dataclass); the hints of config fields and generator arguments:
        ``float``, ``int``, ``bool``, ``str`` (:class:`OneOf` names), ``None``, unions,
        ``tuple[...]``, ``dict[str, ...]``, dataclasses and ``Annotated`` bounds."""
        metadata: tuple[Any, ...] = ()
        if typing.get_origin(hint) is Annotated:
            hint, *extras = typing.get_args(hint)
            metadata = tuple(extras)
        bounds = next((m for m in metadata if isinstance(m, Bounds)), None)
        origin, args = typing.get_origin(hint), typing.get_args(hint)
        if hint is Any:
            return value
        if hint is type(None) or hint is None:
            if value is not None:
                raise self.error(where, f"must be null, got {value!r}")
            return None
        if origin in (Union, types.UnionType):
            return self._union(value, args, where)
        if hint is bool:
            return self.flag(value, where)
        if hint is int:
            return self.integer(value, where, bounds)
        if hint is float:
            return self.number(value, where, bounds)
        if hint is str:
            choices = next((m.names() for m in metadata if isinstance(m, OneOf)), None)
            if choices is not None and value not in choices:
                raise self.error(
                    where,
                    f"must be one of {', '.join(choices)}, got {value!r}{closest(value, choices)}",
                )
            return self.text(value, where)
        if origin is tuple:
            checked = self._tuple(value, args, where, bounds)
            order = next((m for m in metadata if isinstance(m, _Ordered)), None)
            if order is not None and not (
                checked[0] < checked[1] if order.strict else checked[0] <= checked[1]
            ):
                relation = "<" if order.strict else "<="
                raise self.error(
                    where, f"must be (low, high) with low {relation} high, got {value!r}"
                )
            return checked
        if origin is dict or hint is dict:
            return self.mapping(value, where)
        if dataclasses.is_dataclass(hint) and isinstance(hint, type):
            return self._dataclass(value, hint, where)
        raise TypeError(f"FieldReader.typed cannot check the hint {hint!r} of {where}")

    def _union(self, value: Any, options: tuple[Any, ...], where: str) -> Any:
        given = [o for o in options if o is not type(None)]
        if value is None and len(given) < len(options):
            return None
        if len(given) == 1:  # X | None, not None: X's own error
            return self.typed(value, given[0], where)
        for option in given:
            try:
                return self.typed(value, option, where)
            except McGymError:
                continue
        raise self.error(
            where, f"must be {' or '.join(_describe(o) for o in options)}, got {value!r}"
        )

    def _tuple(
        self, value: Any, args: tuple[Any, ...], where: str, bounds: Bounds | None
    ) -> tuple[Any, ...]:
        if not isinstance(value, list | tuple):
            raise self.error(where, f"must be {_describe_tuple(args)}, got {value!r}")
        hints = [args[0]] * len(value) if len(args) == 2 and args[1] is Ellipsis else list(args)
        if len(hints) != len(value):
            raise self.error(where, f"must be {_describe_tuple(args)}, got {value!r}")
        if bounds is not None:
            hints = [Annotated[h, bounds] for h in hints]
        return tuple(
            self.typed(v, h, join(where, i))
            for i, (v, h) in enumerate(zip(value, hints, strict=True))
        )

    def _dataclass(self, value: Any, cls: type, where: str) -> Any:
        if isinstance(value, cls):
            return value
        given = self.mapping(value, where, [f.name for f in dataclasses.fields(cls) if f.init])
        hints = _hints(cls)
        checked = {key: self.typed(v, hints[key], join(where, key)) for key, v in given.items()}
        return cls(**checked)

    def keywords(self, given: Mapping[str, Any], function: Callable[..., Any], where: str) -> dict:
        """Keyword arguments checked against ``function``'s signature and type hints
        (an unknown one suggests the accepted names)."""
        hints = keyword_hints(function)
        checked = self.mapping(given, where, hints)
        return {
            key: self.typed(value, hints[key], join(where, key)) for key, value in checked.items()
        }


def keyword_hints(function: Callable[..., Any]) -> dict[str, Any]:
    """The type hints of a function's keyword arguments (a generator's ``rng`` aside)."""
    hints = dict(_hints(function))
    hints.pop("return", None)
    hints.pop("rng", None)
    return hints


@functools.cache
def _hints(owner: Any) -> dict[str, Any]:
    """``typing.get_type_hints`` with the ``Annotated`` extras, once per class or function."""
    return typing.get_type_hints(owner, include_extras=True)


def _describe(hint: Any) -> str:
    """How an error message names what a hint accepts."""
    if typing.get_origin(hint) is Annotated:
        hint = typing.get_args(hint)[0]
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is type(None):
        return "null"
    if origin is tuple:
        return _describe_tuple(args)
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    return names.get(hint, getattr(hint, "__name__", str(hint)))


def _describe_tuple(args: tuple[Any, ...]) -> str:
    if len(args) == 2 and args[1] is Ellipsis:
        return f"a list of {_describe(args[0])}"
    return f"{len(args)} values ({', '.join(_describe(a) for a in args)})"


def argument_type(hint: Any) -> Callable[[str], Any]:
    """An argparse ``type=`` reading a command-line value as ``hint`` (``int`` or
    ``float`` with its bounds, e.g. :data:`PositiveFloat`); argparse reports a bad one
    as ``argument --NAME: value: must be > 0, got -1.0``."""
    base = typing.get_args(hint)[0] if typing.get_origin(hint) is Annotated else hint

    def convert(text: str) -> Any:
        try:
            value = base(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {_describe(base)}, got {text!r}") from None
        try:
            return FieldReader(McGymError).typed(value, hint, "value")
        except McGymError as error:
            raise argparse.ArgumentTypeError(str(error)) from None

    convert.__name__ = base.__name__
    return convert


def check_fields(instance: Any, error: type[McGymError]) -> None:
    """Check (and convert, see :meth:`FieldReader.typed`) every field of a frozen
    config dataclass against its type hint; call it from ``__post_init__``.

    Raises:
        error: a field of the wrong type or out of its bounds, naming the field.
    """
    reader = FieldReader(error)
    hints = _hints(instance.__class__)
    for item in dataclasses.fields(instance):
        value = getattr(instance, item.name)
        object.__setattr__(instance, item.name, reader.typed(value, hints[item.name], item.name))
