"""Planners and plants by name: a table of built-ins, and entry points for the rest.

A name is what the command line (``--planner``, ``--plant``), batch descriptions and
run records use. Each name maps to a target given as ``"module:attribute"`` and
imported only when that name is used:

- a planner's target is its :class:`~iapf.core.declare.PlannerDeclaration` (name,
  factory, parameter type, output, offers); :func:`make_planner` validates the
  scenario's section of it, builds the factory's context and checks the planner;
- a plant's target is a factory that takes keyword options (``gui=True``, say) and
  returns a plant of the contract in :mod:`iapf.sim.plant`.

Built-ins are the tables :data:`BUILTIN_PLANNERS` and :data:`BUILTIN_PLANTS`: adding
one is one line there. Other distributions add theirs through the entry point groups
:data:`PLANNER_GROUP` (``iapf.planners``) and :data:`PLANT_GROUP` (``iapf.plants``):
the entry point's name is the planner's or plant's name. The physics plants are
entry points of this package's own distribution (``pyproject.toml``), as a plug-in's
would be, so nothing here names a module of ``iapf.physics`` and nothing imports
pybullet until the bullet plant is asked for. ``docs/plugins.md`` has the contracts
and an example.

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

from iapf.core.declare import PlannerDeclaration
from iapf.core.errors import IapfError
from iapf.core.planning import Planner
from iapf.sim.declared import check_sections, context_of, section_params
from iapf.sim.plant import Plant
from iapf.world.scenario import Scenario

PLANNER_GROUP: Final = "iapf.planners"
PLANT_GROUP: Final = "iapf.plants"

#: Built-in planners: name -> ``"module:attribute"`` of its declaration.
BUILTIN_PLANNERS: Final[Mapping[str, str]] = MappingProxyType(
    {
        "tapf": "iapf.core.planners:TAPF",
        "iapf": "iapf.core.planners:IAPF",
        "iapf-literal": "iapf.core.planners:IAPF_LITERAL",
        "iapf-robust": "iapf.planners.robust:ROBUST",
        "dwa": "iapf.planners.dwa:DWA",
        "navigation-function": "iapf.planners.navfn:NAVIGATION_FUNCTION",
        "route-iapf": "iapf.planners.route.follow:ROUTE_IAPF",
        "route-dwa": "iapf.planners.route.follow:ROUTE_DWA",
    }
)

#: Plants built into this module's layer: name -> ``"module:attribute"`` of a factory
#: ``f(**options)``. The physics plants are entry points of the iapf distribution.
BUILTIN_PLANTS: Final[Mapping[str, str]] = MappingProxyType(
    {"kinematic": "iapf.sim.plant:KinematicPlant"}
)

#: The default lists of names, each written once; jobs and the command line read them here.
#: The plant every physics run is compared with (the ideal unicycle).
IDEAL_PLANT: Final = "kinematic"
#: Every plant of the package, the ideal first (``evaluate``'s and ``barn``'s default): see
#: :data:`ALL_PLANTS` below, read from the distribution's entry points.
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


#: The distribution whose ``iapf.plants`` entry points are the package's own plants.
OWN_DISTRIBUTION: Final = "iapf"


def _own_plant_entries() -> list[Entry]:
    return [
        e
        for e in _discover(PLANT_GROUP, None)
        if e.origin.startswith(f"distribution {OWN_DISTRIBUTION} ")
    ]


def _own_plants() -> tuple[str, ...]:
    return (*BUILTIN_PLANTS, *sorted(e.name for e in _own_plant_entries()))


def own_plant_modules() -> tuple[str, ...]:
    """The modules of the package's own plant entry points (its physics plants), sorted,
    read from the distribution's metadata: nothing is imported."""
    return tuple(sorted({e.target.partition(":")[0] for e in _own_plant_entries()}))


#: Every plant of the package, the ideal first (``evaluate``'s and ``barn``'s default).
ALL_PLANTS: Final = _own_plants()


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

    def load(self, name: str) -> object:
        """Import and return the target of ``name`` (see :meth:`entry` for the errors)."""
        entry = self.entry(name)
        where = f"{self.kind} {name!r} = {entry.describe()}"
        if not _TARGET.fullmatch(entry.target.replace(" ", "")):
            raise RegistryError(f"{where}: the target must be given as 'module:attribute'")
        module_name, _, attribute = entry.target.replace(" ", "").partition(":")
        try:
            found: object = operator.attrgetter(attribute)(importlib.import_module(module_name))
        except Exception as exc:  # whatever the import raised, the user gets one line
            raise RegistryError(f"{where} cannot be loaded: {_one_line(exc)}") from None
        return found

    def factory(self, name: str) -> Callable[..., Any]:
        """Import and return the factory of ``name`` (see :meth:`entry` for the errors)."""
        found = self.load(name)
        if not callable(found):
            where = f"{self.kind} {name!r} = {self.entry(name).describe()}"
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
        return self.call(name, self.factory(name), *args, **options)

    def call(self, name: str, factory: Callable[..., Any], *args: Any, **options: Any) -> Any:
        """``factory(*args, **options)`` for ``name``, its failures and its result checked
        as :meth:`build` says."""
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


def declaration(name: str, registry: Registry | None = None) -> PlannerDeclaration[Any]:
    """The declaration of planner ``name`` (imported on first use).

    Raises
    ------
    RegistryError
        Unknown or ambiguous name, a target that cannot be loaded, not a
        :class:`~iapf.core.declare.PlannerDeclaration`, or declaring another name.
    """
    planners = registry or PLANNERS
    found = planners.load(name)
    where = f"planner {name!r} = {planners.entry(name).describe()}"
    if not isinstance(found, PlannerDeclaration):
        raise RegistryError(
            f"{where} is a {type(found).__name__}, not an iapf.api.PlannerDeclaration"
        )
    if found.name != name:
        raise RegistryError(f"{where} declares the name {found.name!r}; it must be {name!r}")
    return found


def needs_map(name: str) -> bool:
    """Whether planner ``name`` plans over the obstacles it is built with (a map): under
    ``sensing: lidar`` it is built from the map of the scans so far, and rebuilt as it
    grows (:mod:`iapf.sim.laser_sight`)."""
    return declaration(name).offers.needs_map


def offers_field(name: str) -> bool:
    """Whether planner ``name`` declares a potential field to map (``iapf field``)."""
    return declaration(name).offers.field


def planner_sections(registry: Registry | None = None) -> dict[str, type]:
    """Every declared ``planners:`` section and its parameter type (a name that fails
    to load is left out: it fails with its own message when a run names it)."""
    planners = registry or PLANNERS
    sections: dict[str, type] = {}
    for name in planners.names():
        try:
            found = declaration(name, planners)
        except RegistryError:
            continue
        sections.setdefault(found.section, found.params)
    return sections


def check_scenario(scenario: Scenario, registry: Registry | None = None) -> None:
    """Refuse a ``planners:`` section of ``scenario`` that no declared planner reads
    (:class:`~iapf.core.errors.InputFileError` naming the file and the section)."""
    planners = registry or PLANNERS
    if set(scenario.planners.sections()) - set(planners.names()):
        check_sections(scenario, planner_sections(planners))


def planner_params(name: str, scenario: Scenario) -> object:
    """The parameters of planner ``name`` in ``scenario`` (its section, validated)."""
    return section_params(declaration(name), scenario)


def make_planner(name: str, scenario: Scenario, registry: Registry | None = None) -> Planner:
    """Build the planner ``name`` for ``scenario`` (from ``registry``, :data:`PLANNERS`
    when None).

    Its parameters are the scenario's section of it, validated as its declared type;
    the factory gets the :class:`~iapf.core.declare.PlannerContext` of the run.

    Raises
    ------
    RegistryError
        See :func:`declaration`; the factory raises, or its planner breaks the
        contract or is not of the declared output.
    iapf.core.errors.InputFileError
        The scenario's section of the planner is invalid.
    """
    planners = registry or PLANNERS
    found = declaration(name, planners)
    check_scenario(scenario, planners)
    context = context_of(scenario, section_params(found, scenario))
    made = cast(Planner, planners.call(name, found.factory, context))
    if made.output != found.output:
        raise RegistryError(
            f"planner {name!r} declares output {found.output!r} but its factory returned a "
            f"{type(made).__name__} with output {made.output!r}"
        )
    if found.offers.field and not callable(getattr(made, "evaluate", None)):
        raise RegistryError(
            f"planner {name!r} declares a field to map but its {type(made).__name__} has no "
            "evaluate(points, goal, centres) method"
        )
    return made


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
    """The Markdown tables of the package's planners and plants, for ``docs/plugins.md``.

    Read from each planner's declaration, and from each plant factory's docstring (the
    bullet plant's import loads pybullet).
    """
    rows = [
        "| planner | output | offers | parameters (`planners:` section) | declaration "
        "| what it is |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, target in PLANNERS.builtins.items():
        found = declaration(name)
        offers = ", ".join(found.offers.names()) or "-"
        params = f"`{found.params.__name__}` (`{found.section}`)"
        rows.append(
            f"| `{name}` | `{found.output}` | {offers} | {params} | `{target}` | {found.summary} |"
        )
    rows += ["", "| plant | factory | what it is |", "| --- | --- | --- |"]
    for name in ALL_PLANTS:
        factory = PLANTS.factory(name)
        summary = (inspect.getdoc(factory) or "").split("\n\n")[0].replace("\n", " ")
        summary = re.sub(r":\w+:`", "`", summary).replace("``", "`")  # reST to Markdown
        rows.append(f"| `{name}` | `{PLANTS.entry(name).target}` | {summary} |")
    return "\n".join(rows) + "\n"
