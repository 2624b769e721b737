"""The behaviours by name: the one resolver every part of ld19 that runs or evaluates a behaviour reads.

An entry (:class:`BehaviourEntry`) per behaviour and family carries the policy (a pure function ``(scan, state,
*, now, params) -> (twist, new state)``), its ``Params`` class, its state, and what the toolchain needs besides:
the random-room runs of ``ld19 evaluate`` (:class:`Trials`), the metrics of a closed-loop run, how the report shows
them (:class:`Report`), the demo's target and the window ``ld19 view`` draws.

The library's entries are :mod:`ld19.sim.library` (each family of :data:`behaviours.FAMILIES`). A user's behaviour
joins by one Python entry point in the group :data:`GROUP` (its name the behaviour's, its object a
:class:`BehaviourEntry`), loaded on first use; or it is passed as an entry wherever a name is taken
(:func:`ld19.sim.run`, ``DrivenLD19``, ``BehaviourRunner``, ``export_log``, ``run_demo``). Nothing here holds state
that changes: the table is the library's entries and the installed entry points, read once per process.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, is_dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import TYPE_CHECKING, Any, Final

from ..errors import LD19TypeError, LD19ValueError

if TYPE_CHECKING:
    from .loop import RunResult, TargetMotion
    from .world import World

__all__ = ["GROUP", "BehaviourEntry", "Registry", "Report", "Trials", "behaviour_registry", "resolve"]

GROUP: Final = "ld19.behaviours"  #: the entry-point group of users' behaviours

Record = dict[str, Any]


@dataclass(frozen=True, slots=True)
class Trials:
    """A behaviour's runs in each random room of ``ld19 evaluate``: ``seconds`` (simulated s) with each footprint
    radius of ``footprints`` (m); ``target`` places a still target of radius 0.1 m at a gap in ``(lo, hi)`` m and a
    bearing within +-``bound`` deg (``((lo, hi), bound)``), or none; ``poles``: also in the thin-pole rooms."""

    seconds: float = 20.0
    footprints: tuple[float, ...] = (0.10,)
    target: tuple[tuple[float, float], float] | None = None
    poles: bool = False


@dataclass(frozen=True, slots=True)
class Report:
    """How the evaluation's report shows a behaviour: ``table(runs, families, report)`` its section over the random
    rooms (markdown; ``runs`` its records, ``report`` the whole report dict), ``outcome(record)`` one named
    scenario's result (text; the records' units: m, s, deg). ``None``: the generic ones of :mod:`ld19.sim.tables`
    (contacts, distance driven in m)."""

    table: Callable[[list[Record], Sequence[str], Record], str] | None = None
    outcome: Callable[[Record], str] | None = None


def _class(name: str, value: object) -> None:
    if not isinstance(value, type):
        raise LD19TypeError(f"{name} must be a class, got {type(value).__qualname__} {value!r}")


@dataclass(frozen=True, slots=True)
class BehaviourEntry:
    """One behaviour of one family; see the module docstring.

    ``policy(scan, state, *, now, params)`` returns ``(twist, state)`` (``twist.linear_x`` m/s, ``angular_z``
    rad/s, robot frame REP-103; ``now`` s); ``params`` is its parameter class (``params()`` the defaults; it
    validates itself), ``state`` the class of the state it returns (``None``: unchecked) and ``initial_state`` what
    the first call gets. ``metrics(result)`` adds its own measures of a closed-loop :class:`~ld19.sim.RunResult`
    (a dict, keys ending in their unit) to the common ones; ``demo_target(world)`` is the demo's target
    (``None``: none); ``window(params)`` the sector ``ld19 view`` draws (``threshold`` m, ``scan_angle`` and
    ``half_angle`` rad), ``None`` for none.
    """

    name: str
    family: str
    policy: Callable[..., tuple[Any, Any]]
    params: type
    state: type | None = None
    initial_state: Any = None
    trials: Trials = field(default_factory=Trials)
    metrics: Callable[[RunResult], Record] | None = None
    report: Report = field(default_factory=Report)
    demo_target: Callable[[World], TargetMotion | None] | None = None
    window: Callable[[Any], Mapping[str, float]] | None = None

    def __post_init__(self) -> None:
        for name in ("name", "family"):
            value = getattr(self, name)
            if not isinstance(value, str):
                raise LD19TypeError(f"{name} must be a str, got {type(value).__qualname__} {value!r}")
            if not value.isidentifier():
                raise LD19ValueError(f"{name}={value!r} must be a name (letters, digits, _; not starting with a digit)")
        if not callable(self.policy):
            raise LD19TypeError(f"policy must be callable (scan, state, *, now, params), got {self.policy!r}")
        _class("params", self.params)
        if self.state is not None:
            _class("state", self.state)
        for name, cls in (("trials", Trials), ("report", Report)):
            if not isinstance(getattr(self, name), cls):
                raise LD19TypeError(f"{name} must be a {cls.__qualname__}, got {getattr(self, name)!r}")

    def defaults(self) -> Any:
        """The behaviour's default parameters, ``params()``."""
        return self.params()

    def checked(self, params: object = None) -> Any:
        """``params`` if it is a ``self.params``, the defaults for ``None``, else :class:`~ld19.errors.LD19TypeError`
        naming the class expected (parameters of another family or behaviour, say)."""
        if params is None:
            return self.defaults()
        if not isinstance(params, self.params):
            raise LD19TypeError(
                f"params must be a {self.params.__module__}.{self.params.__qualname__} (behaviour {self.name!r}, "
                f"family {self.family!r}), got {type(params).__module__}.{type(params).__qualname__}"
            )
        return params

    def told(self, footprint_radius: float) -> Any:
        """The default parameters, told the robot's footprint radius (m) when the class has that field."""
        names = {f.name for f in fields(self.params)} if is_dataclass(self.params) else set()
        return self.params(footprint_radius=footprint_radius) if "footprint_radius" in names else self.params()

    def step(self, scan: Any, state: Any, now: float, params: Any) -> tuple[Any, Any]:
        """One call of the policy; a state of the wrong class raises :class:`~ld19.errors.LD19TypeError`."""
        twist, new = self.policy(scan, state, now=now, params=params)
        if self.state is not None and not isinstance(new, self.state):
            raise LD19TypeError(
                f"behaviour {self.name!r} returned a {type(new).__qualname__} state, expected {self.state.__qualname__}"
            )
        return twist, new


def _plugin_error(point: EntryPoint, what: str) -> str:
    dist = point.dist.name if point.dist is not None else "an unknown distribution"
    return f"behaviour plug-in {point.name!r} of {dist} (entry point {point.value!r} in {GROUP}): {what}"


def _load(point: EntryPoint) -> BehaviourEntry:
    """The entry an entry point names; a failure raises an ld19 error naming its distribution and entry point."""
    try:
        entry = point.load()
    except Exception as exc:
        raise LD19ValueError(_plugin_error(point, f"failed to load: {type(exc).__name__}: {exc}")) from exc
    if not isinstance(entry, BehaviourEntry):
        raise LD19TypeError(_plugin_error(point, f"expected a BehaviourEntry, got {type(entry).__qualname__}"))
    if entry.name != point.name:
        raise LD19ValueError(_plugin_error(point, f"its entry is named {entry.name!r}, not {point.name!r}"))
    return entry


class Registry:
    """The behaviours by name and family: ``entries`` (the library's, in order) and the entry points ``plugins``
    (each loaded when its name is first asked for; a plug-in cannot replace an entry of the same family). Names
    only: unitless."""

    def __init__(self, entries: Iterable[BehaviourEntry], plugins: Iterable[EntryPoint] = ()) -> None:
        self._entries: dict[str, list[BehaviourEntry]] = {}
        for entry in entries:
            self._entries.setdefault(entry.name, []).append(entry)
        self._library = tuple(self._entries)
        self._plugins: dict[str, list[EntryPoint]] = {}
        for point in plugins:
            self._plugins.setdefault(point.name, []).append(point)

    @property
    def library(self) -> tuple[str, ...]:
        """The library's own behaviour names, in order (``ld19 evaluate`` runs these by default)."""
        return self._library

    @property
    def names(self) -> tuple[str, ...]:
        """Every behaviour name: the library's, then the plug-ins' (read without loading them)."""
        return (*self._library, *(n for n in self._plugins if n not in self._library))

    def entries(self, name: str) -> tuple[BehaviourEntry, ...]:
        """Every family's entry of ``name`` (the library's first), loading its plug-ins now; an unknown name raises
        :class:`~ld19.errors.LD19ValueError` listing the known ones."""
        if not isinstance(name, str):
            raise LD19TypeError(f"behaviour must be a name (str) or a BehaviourEntry, got {type(name).__qualname__}")
        loaded = [(point, _load(point)) for point in self._plugins.get(name, ())]  # a broken one stays, and fails again
        for point, entry in loaded:
            if any(e.family == entry.family for e in self._entries.get(name, ())):
                raise LD19ValueError(_plugin_error(point, f"family {entry.family!r} already has {name!r}"))
            self._entries.setdefault(name, []).append(entry)
        self._plugins.pop(name, None)
        if name not in self._entries:
            raise LD19ValueError(f"unknown behaviour {name!r}: expected one of {', '.join(self.names)}")
        return tuple(self._entries[name])

    def get(self, name: str, family: str | None = None) -> BehaviourEntry:
        """The entry of ``name`` in ``family`` (``None``: its first, the seed family's for the library's)."""
        found = self.entries(name)
        if family is None:
            return found[0]
        for entry in found:
            if entry.family == family:
                return entry
        raise LD19ValueError(
            f"behaviour {name!r} has no family {family!r}: expected one of {', '.join(e.family for e in found)}"
        )


@functools.cache  # once per process: the library's entries and the installed entry points do not change
def behaviour_registry() -> Registry:
    """The process's registry: :data:`ld19.sim.library.ENTRIES` and the entry points of :data:`GROUP` (unitless)."""
    from .library import ENTRIES

    return Registry(ENTRIES, entry_points(group=GROUP))


def resolve(behaviour: str | BehaviourEntry, family: str | None = None) -> BehaviourEntry:
    """``behaviour`` itself when it is an entry (then ``family`` must be ``None`` or its own), else
    ``behaviour_registry().get(behaviour, family)`` (names only: unitless)."""
    if isinstance(behaviour, BehaviourEntry):
        if family is not None and family != behaviour.family:
            raise LD19ValueError(f"family={family!r}, but the entry {behaviour.name!r} is of {behaviour.family!r}")
        return behaviour
    return behaviour_registry().get(behaviour, family)
