"""Planners and plants by name: a table of built-ins, and entry points for the rest.

A name is what the command line (``--planner``, ``--plant``), batch descriptions and
run records use. Each name maps to a *factory*, given as ``"module:attribute"`` and
imported only when that name is built, so ``iapf.sim`` never imports
``iapf.physics`` (nor pybullet) until the bullet plant is asked for:

- a planner factory takes the validated :class:`~iapf.world.scenario.Scenario` and
  returns a planner of the contract in :mod:`iapf.core.planning`;
- a plant factory takes keyword options (``gui=True``, say) and returns a plant of
  the contract in :mod:`iapf.sim.plant`.

Built-ins are the tables :data:`BUILTIN_PLANNERS` and :data:`BUILTIN_PLANTS`: adding
one is one line there. Other distributions add theirs through the entry point groups
:data:`PLANNER_GROUP` (``iapf.planners``) and :data:`PLANT_GROUP` (``iapf.plants``):
the entry point's name is the planner's or plant's name. ``docs/plugins.md`` has
the contracts and an example.

Every failure is a :class:`RegistryError` with a one-line message: an unknown name,
a name claimed twice (two distributions, or one shadowing a built-in: the name is
refused rather than one claimant silently winning), an entry point that cannot be
imported, a factory that is not callable, does not take the arguments, or returns
something that does not keep the contract.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.metadata
import inspect
import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cache
from types import MappingProxyType
from typing import Any, Final, cast

from iapf.core.errors import IapfError
from iapf.core.planning import Planner
from iapf.sim.plant import Plant
from iapf.world.scenario import Goal, Pose, Scenario

PLANNER_GROUP: Final = "iapf.planners"
PLANT_GROUP: Final = "iapf.plants"

#: Built-in planners: name -> ``"module:attribute"`` of a factory ``f(scenario)``.
BUILTIN_PLANNERS: Final[Mapping[str, str]] = MappingProxyType(
    {
        "tapf": "iapf.sim.factories:tapf",
        "iapf": "iapf.sim.factories:iapf",
        "iapf-literal": "iapf.sim.factories:iapf_literal",
        "iapf-robust": "iapf.core.robust:make",
        "dwa": "iapf.core.dwa:make",
        "navigation-function": "iapf.core.navfn:make",
        "route-iapf": "iapf.core.route_follow:make_iapf",
        "route-dwa": "iapf.core.route_follow:make_dwa",
    }
)

#: Planners that plan over the obstacles they are built with (a map): under
#: ``sensing: lidar`` they are built from the map of the scans so far, and rebuilt
#: as it grows (:mod:`iapf.sim.laser_sight`).
MAP_PLANNERS: Final = frozenset({"route-iapf", "route-dwa", "navigation-function"})

#: Built-in plants: name -> ``"module:attribute"`` of a factory ``f(**options)``.
BUILTIN_PLANTS: Final[Mapping[str, str]] = MappingProxyType(
    {
        "kinematic": "iapf.sim.plant:KinematicPlant",
        "bullet": "iapf.physics.bullet_plant:BulletPlant",
        "mujoco": "iapf.physics_mujoco:MujocoPlant",
    }
)

#: The default lists of names, each written once; jobs and the command line read them here.
#: The plant every physics run is compared with (the ideal unicycle).
IDEAL_PLANT: Final = "kinematic"
#: Every built-in plant, the ideal first (``evaluate``'s and ``barn``'s default).
ALL_PLANTS: Final = tuple(BUILTIN_PLANTS)
#: The ideal and the default physics plant (``batch``'s and ``study``'s default).
PAIR_PLANTS: Final = (IDEAL_PLANT, "bullet")
#: The paper's two planners (``batch``'s default).
PAPER_PLANNERS: Final = ("tapf", "iapf")
#: The paper's planners and IAPF exactly as printed (``evaluate``'s default).
EVALUATE_PLANNERS: Final = (*PAPER_PLANNERS, "iapf-literal")

_BUILT_IN: Final = "built in"
_TARGET = re.compile(r"[A-Za-z_][\w.]*:[A-Za-z_][\w.]*")


class RegistryError(IapfError, ValueError):
    """An unknown, ambiguous or broken planner or plant (one line; CLI exit status 2)."""


@dataclass(frozen=True)
class Entry:
    """One claim on a name.

    Attributes
    ----------
    name
        The planner's or plant's name.
    target
        The factory, ``"module:attribute"``.
    origin
        ``"built in"``, or the distribution (name and version) whose entry point it is.
    """

    name: str
    target: str
    origin: str

    def describe(self) -> str:
        """``target (origin)``, for messages."""
        return f"{self.target} ({self.origin})"


@cache
def _discover(group: str, path: tuple[str, ...] | None) -> tuple[Entry, ...]:
    """Entry points of ``group`` in the distributions on ``path`` (None: ``sys.path``).

    Cached: installed metadata does not change under a running process, and batch
    validation asks once per run. A distribution found twice on the path counts once
    (the first, as for imports). Nothing is imported here.
    """
    dists = (
        importlib.metadata.distributions()
        if path is None
        else importlib.metadata.distributions(path=list(path))
    )
    seen: set[str] = set()
    found: list[Entry] = []
    for dist in dists:
        name = dist.metadata["Name"] or "an unnamed distribution"
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in seen:
            continue
        seen.add(key)
        for point in dist.entry_points:
            if point.group == group:
                found.append(Entry(point.name, point.value, f"distribution {name} {dist.version}"))
    return tuple(found)


@dataclass(frozen=True)
class Registry:
    """Names of one kind (planners or plants) and how to build them.

    Parameters
    ----------
    kind
        ``"planner"`` or ``"plant"``, for messages.
    group
        Entry point group searched for third-party factories.
    builtins
        Name -> ``"module:attribute"`` of each built-in factory.
    check
        ``check(obj, name)`` raises :class:`RegistryError` when ``obj``, a factory's
        result, does not keep the contract.
    path
        Where to look for distributions; None for ``sys.path`` (tests point it at a
        folder holding a fake distribution).
    """

    kind: str
    group: str
    builtins: Mapping[str, str]
    check: Callable[[object, str], None]
    path: tuple[str, ...] | None = None

    def claims(self) -> dict[str, list[Entry]]:
        """Every name with all its claims: built-ins first, then entry points in name order."""
        table = {name: [Entry(name, target, _BUILT_IN)] for name, target in self.builtins.items()}
        for entry in sorted(_discover(self.group, self.path), key=lambda e: (e.name, e.origin)):
            table.setdefault(entry.name, []).append(entry)
        return table

    def names(self) -> tuple[str, ...]:
        """Every name, each once (an ambiguous one too: it fails when used)."""
        return tuple(self.claims())

    def entry(self, name: str) -> Entry:
        """The one claim on ``name``.

        Raises
        ------
        RegistryError
            ``name`` is unknown, or claimed more than once.
        """
        table = self.claims()
        found = table.get(name)
        if not found:
            hint = difflib.get_close_matches(name, list(table), n=1)
            raise RegistryError(
                f"unknown {self.kind} {name!r}"
                + (f"; did you mean {hint[0]!r}?" if hint else "")
                + f" (choose one of {', '.join(table)})"
            )
        if len(found) > 1:
            claims = "; ".join(e.describe() for e in found)
            raise RegistryError(
                f"{self.kind} name {name!r} is claimed {len(found)} times: {claims}; uninstall "
                f"one distribution or rename its entry point in group {self.group!r}"
            )
        return found[0]

    def require(self, name: str) -> None:
        """Raise :class:`RegistryError` unless ``name`` names exactly one factory."""
        self.entry(name)

    def factory(self, name: str) -> Callable[..., Any]:
        """Import and return the factory of ``name`` (see :meth:`entry` for the errors)."""
        entry = self.entry(name)
        where = f"{self.kind} {name!r} = {entry.describe()}"
        if not _TARGET.fullmatch(entry.target.replace(" ", "")):
            raise RegistryError(f"{where}: the factory must be given as 'module:attribute'")
        module_name, _, attribute = entry.target.replace(" ", "").partition(":")
        try:
            found = operator.attrgetter(attribute)(importlib.import_module(module_name))
        except Exception as exc:  # whatever the import raised, the user gets one line
            raise RegistryError(f"{where} cannot be loaded: {_one_line(exc)}") from None
        if not callable(found):
            raise RegistryError(f"{where} is not a callable factory (it is {type(found).__name__})")
        return cast(Callable[..., Any], found)

    def build(self, name: str, *args: Any, **options: Any) -> Any:
        """Call the factory of ``name`` and check what it returns.

        Raises
        ------
        RegistryError
            See :meth:`factory`; or the factory does not take these arguments, raises,
            or returns something that does not keep the contract.
        """
        factory = self.factory(name)
        try:
            inspect.signature(factory).bind(*args, **options)
        except TypeError as exc:
            given = ", ".join([type(a).__name__ for a in args] + [f"{k}=..." for k in options])
            raise RegistryError(
                f"{self.kind} {name!r} = {self.entry(name).describe()}: its factory does not "
                f"take ({given}): {exc}"
            ) from None
        except ValueError:  # no signature to check (a C callable): let the call decide
            pass
        try:
            made = factory(*args, **options)
        except IapfError:
            raise  # the package's own errors already say what is wrong, in one line
        except Exception as exc:
            entry = self.entry(name)
            raise RegistryError(
                f"the factory of {self.kind} {name!r} = {entry.describe()} failed: {_one_line(exc)}"
            ) from exc
        self.check(made, name)
        return made


def _one_line(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def _check_named(obj: object, name: str, kind: str) -> None:
    got = getattr(obj, "name", None)
    if got != name:
        raise RegistryError(
            f"the factory of {kind} {name!r} returned a {type(obj).__name__} named {got!r}; "
            f"its name attribute must be {name!r}, the name it is registered under"
        )


def check_planner(obj: object, name: str) -> None:
    """Refuse a planner that breaks the contract of :mod:`iapf.core.planning`.

    It must be named ``name``, say ``output = "force"`` or ``"command"``, and have
    the method of that name.
    """
    output = getattr(obj, "output", None)
    if output not in ("force", "command"):
        raise RegistryError(
            f"the factory of planner {name!r} returned a {type(obj).__name__} whose output is "
            f"{output!r}; a planner's output must be 'force' or 'command'"
        )
    if not callable(getattr(obj, output, None)):
        raise RegistryError(
            f"the factory of planner {name!r} returned a {type(obj).__name__} with output "
            f"{output!r} but no {output}() method"
        )
    _check_named(obj, name, "planner")


def check_plant(obj: object, name: str) -> None:
    """Refuse a plant that breaks the contract of :mod:`iapf.sim.plant`."""
    missing = [m for m in ("reset", "step", "close") if not callable(getattr(obj, m, None))]
    if missing or not hasattr(obj, "state"):
        lacks = ", ".join(
            [f"{m}()" for m in missing] + ([] if hasattr(obj, "state") else ["state"])
        )
        raise RegistryError(
            f"the factory of plant {name!r} returned a {type(obj).__name__}, which lacks {lacks}"
        )
    _check_named(obj, name, "plant")


#: The planners: built-ins and the ``iapf.planners`` entry points.
PLANNERS: Final = Registry("planner", PLANNER_GROUP, BUILTIN_PLANNERS, check_planner)
#: The plants: built-ins and the ``iapf.plants`` entry points.
PLANTS: Final = Registry("plant", PLANT_GROUP, BUILTIN_PLANTS, check_plant)


def planner_names() -> tuple[str, ...]:
    """Every registered planner name (built-ins first)."""
    return PLANNERS.names()


def plant_names() -> tuple[str, ...]:
    """Every registered plant name (built-ins first)."""
    return PLANTS.names()


def make_planner(name: str, scenario: Scenario) -> Planner:
    """Build the planner ``name`` for ``scenario`` (its parameters come from there)."""
    return cast(Planner, PLANNERS.build(name, scenario))


def make_plant(name: str, **options: Any) -> Plant:
    """Build the plant ``name``; ``options`` go to its factory (``gui=True`` for bullet)."""
    return cast(Plant, PLANTS.build(name, **options))


def plant_takes(name: str, option: str) -> bool:
    """Whether the factory of plant ``name`` takes the keyword ``option`` (``camera``, say).

    A capability check without building the plant: ``iapf run --animate`` asks it for
    ``camera`` before building a plant that renders its own frames.
    """
    try:
        parameters = inspect.signature(PLANTS.factory(name)).parameters
    except ValueError:  # no signature to read (a C callable)
        return False
    return option in parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()
    )


def refresh() -> None:
    """Forget the entry points found so far (after installing a distribution in-process)."""
    _discover.cache_clear()


def builtin_table() -> str:
    """The Markdown table of the built-in planners and plants, for ``docs/plugins.md``.

    Loads every built-in factory (the bullet plant's imports pybullet) and builds each
    planner once, to read its ``output``.
    """
    probe = Scenario(name="probe", start=Pose(x=0.0, y=0.0), goal=Goal(x=1.0, y=0.0))
    rows = ["| kind | name | output | factory | what it is |", "| --- | --- | --- | --- | --- |"]
    for registry in (PLANNERS, PLANTS):
        for name, target in registry.builtins.items():
            factory = registry.factory(name)
            output = "-"
            if registry is PLANNERS:
                output = f"`{make_planner(name, probe).output}`"
            summary = (inspect.getdoc(factory) or "").split("\n\n")[0].replace("\n", " ")
            summary = re.sub(r":\w+:`", "`", summary).replace("``", "`")  # reST to Markdown
            rows.append(f"| {registry.kind} | `{name}` | {output} | `{target}` | {summary} |")
    return "\n".join(rows) + "\n"
