"""Result manifests: what produced an output folder, and the sha256 of every file it wrote.

Every ``iapf run``, ``iapf evaluate``, ``iapf batch``, ``iapf study`` and
``iapf envelope`` output folder ends with ``manifest.json``, written last by
:func:`write_manifest`. It records

- the versions, commit, source hash, platform and Docker base image
  (:mod:`iapf.provenance.environment`);
- the job: its kind and its validated configuration as data (``{"kind": "evaluate",
  "config": {...}}``), which :mod:`iapf.jobs.reproduce` validates again and runs; never
  an output path, an executor or a command line;
- the sha256 of every scenario and of the parameters used, and the seeds;
- the tolerance that a re-run is held to (:class:`~iapf.provenance.tolerance.Tolerance`),
  including the columns and files that are volatile by nature (wall-clock timing) and
  so never compared;
- the sha256 and size of every file the job wrote, and of no other: a file left in the
  folder by someone else is never certified.

:func:`read_manifest` loads one back, validated, as a :class:`Manifest`.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
from collections.abc import Iterable, Mapping
from pathlib import Path, PurePosixPath
from typing import Any, Final

from iapf.core.hashing import sha256_hex, sha256_json
from iapf.core.outfile import write_output
from iapf.provenance.environment import environment, plugin_packages, sha256_file
from iapf.provenance.jsonable import to_jsonable as to_jsonable
from iapf.provenance.tolerance import DEFAULT_VOLATILE_COLUMNS as DEFAULT_VOLATILE_COLUMNS
from iapf.provenance.tolerance import ColumnTolerance as ColumnTolerance
from iapf.provenance.tolerance import ManifestError as ManifestError
from iapf.provenance.tolerance import Tolerance as Tolerance

#: File name of the manifest inside an output folder.
MANIFEST_NAME: Final = "manifest.json"
#: Files made from the others after the manifest (the folder's HTML page): not results.
DERIVED_NAMES: Final = ("index.html",)
#: Version of the manifest layout; :func:`read_manifest` refuses others.
SCHEMA_VERSION: Final = 2


@dataclasses.dataclass(frozen=True)
class FileRecord:
    """One result file: its sha256 (hex) and size [bytes]."""

    sha256: str
    size: int


@dataclasses.dataclass(frozen=True)
class ScenarioRecord:
    """One scenario used: the sha256 of its bytes, and its path when it came from a file."""

    sha256: str
    source: str | None


@dataclasses.dataclass(frozen=True)
class Manifest:
    """A loaded ``manifest.json`` (see the module docstring for what each part means)."""

    schema_version: int
    created_utc: str
    iapf_version: str
    git_commit: str | None
    git_dirty: bool | None
    source_sha256: str | None
    python: str
    packages: Mapping[str, str | None]
    platform: Mapping[str, str]
    job: Mapping[str, Any]
    scenarios: Mapping[str, ScenarioRecord]
    parameters_sha256: str
    parameters: Mapping[str, Any]
    seeds: tuple[int, ...]
    tolerance: Tolerance
    files: Mapping[str, FileRecord]

    def environment(self) -> dict[str, Any]:
        """Versions and platform, flattened, for comparing two manifests."""
        env: dict[str, Any] = {"iapf": self.iapf_version, "python": self.python}
        env.update({f"package {k}": v for k, v in self.packages.items()})
        env.update({f"platform {k}": v for k, v in self.platform.items()})
        env["git commit"] = self.git_commit
        env["source sha256"] = self.source_sha256
        return env


def write_manifest(
    out_dir: Path,
    *,
    job: Mapping[str, Any],
    files: Iterable[str],
    scenarios: Mapping[str, str | Path | bytes],
    parameters: Mapping[str, Any],
    seeds: Iterable[int],
    tolerance: Mapping[str, Any] | Tolerance | None = None,
) -> Path:
    """Write ``out_dir/manifest.json``; call it after every result file is written.

    Parameters
    ----------
    out_dir
        The output folder.
    job
        The job as data: ``{"kind": str, "config": {...}}`` in JSON types
        (:func:`iapf.jobs.config.job_record`).
    files
        The files the job wrote, as POSIX paths relative to ``out_dir``; only these
        are hashed and certified.
    scenarios
        Scenario name to its source: a :class:`~pathlib.Path` (or a ``str`` naming an
        existing file) is hashed as the file's bytes; other strings and ``bytes`` are
        hashed as the scenario's content.
    parameters
        Everything else the runs depended on; turned into JSON first
        (:func:`~iapf.provenance.jsonable.to_jsonable`), kept with its sha256.
    seeds
        Random seeds used (empty when nothing random ran).
    tolerance
        What a re-run is held to (see :meth:`~iapf.provenance.tolerance.Tolerance.from_json`);
        ``None`` means exact numbers with
        :data:`~iapf.provenance.tolerance.DEFAULT_VOLATILE_COLUMNS` ignored.

    Returns
    -------
    Path
        The manifest's path.

    Raises
    ------
    ManifestError
        When ``out_dir`` is not a folder, a listed file is missing or outside it, a
        scenario file cannot be read, or a parameter has no JSON form.
    """
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise ManifestError(f"{out_dir}: output folder does not exist")
    if tolerance is None:
        tol = Tolerance()
    elif isinstance(tolerance, Tolerance):
        tol = tolerance
    else:
        tol = Tolerance.from_json(tolerance)
    params_json = to_jsonable(dict(parameters), "parameters")
    env = environment()
    env["packages"] = {**env["packages"], **plugin_packages(job)}  # plug-ins contributed code
    data: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "created_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        **env,
        "job": _job(to_jsonable(dict(job), "job")),
        "scenarios": {
            name: dataclasses.asdict(_scenario_record(name, source))
            for name, source in sorted(scenarios.items())
        },
        "parameters_sha256": sha256_json(params_json),
        "parameters": params_json,
        "seeds": [_seed(s) for s in seeds],
        "tolerance": tol.to_json(),
        "files": {rel: dataclasses.asdict(rec) for rel, rec in hash_files(out_dir, files).items()},
    }
    return write_output(out_dir / MANIFEST_NAME, json.dumps(data, indent=2) + "\n")


def read_manifest(path: Path) -> Manifest:
    """Load and validate a manifest.

    Parameters
    ----------
    path
        The ``manifest.json`` file, or the output folder that holds it.

    Raises
    ------
    ManifestError
        When the file is missing, is not JSON, or a field is missing or of the wrong kind;
        the message names the file and the field.
    """
    path = Path(path)
    if path.is_dir():
        path = path / MANIFEST_NAME
    if not path.is_file():
        raise ManifestError(f"{path}: no manifest (is this an iapf output folder?)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ManifestError(f"{path}: not a readable JSON manifest: {exc}") from None
    except RecursionError:
        raise ManifestError(f"{path}: not a manifest: nested too deep to read") from None
    try:
        return _parse_manifest(data)
    except ManifestError as exc:
        raise ManifestError(f"{path}: {exc}") from None
    except (OverflowError, RecursionError, TypeError, ValueError) as exc:
        # a number too large for a float, a value nested too deep, a value of no known kind
        kind = type(exc).__name__
        raise ManifestError(f"{path}: a value it records cannot be used ({kind})") from None


def hash_result_files(out_dir: Path) -> dict[str, FileRecord]:
    """sha256 and size of every file under ``out_dir`` by POSIX relative path.

    The manifest and the page built from the folder (:data:`DERIVED_NAMES`) are left out.
    """
    skip = {MANIFEST_NAME, MANIFEST_NAME + ".tmp", *DERIVED_NAMES}
    rels = [p.relative_to(out_dir).as_posix() for p in Path(out_dir).rglob("*") if p.is_file()]
    return hash_files(out_dir, (r for r in rels if r not in skip))


def hash_files(out_dir: Path, files: Iterable[str]) -> dict[str, FileRecord]:
    """sha256 and size of the listed files of ``out_dir``, sorted by path.

    Raises
    ------
    ManifestError
        A path that is not a plain relative path inside ``out_dir``, or not a file.
    """
    records: dict[str, FileRecord] = {}
    for rel in sorted(set(files)):
        file = inside(out_dir, rel)
        if file is None or not file.is_file():
            raise ManifestError(f"{out_dir}: {rel!r} is not a file inside the folder")
        records[rel] = FileRecord(sha256=sha256_file(file), size=file.stat().st_size)
    return records


def plain_relative(rel: str) -> bool:
    """True for a non-empty relative POSIX path with no ``..`` and no backslash."""
    pure = PurePosixPath(rel)
    return bool(rel) and not pure.is_absolute() and ".." not in pure.parts and "\\" not in rel


def inside(folder: Path, rel: str) -> Path | None:
    """``folder / rel`` when ``rel`` is :func:`plain_relative` and stays inside ``folder``
    (no symbolic link out of it); else None."""
    if not plain_relative(rel):
        return None
    path = Path(folder) / PurePosixPath(rel)
    try:
        path.resolve().relative_to(Path(folder).resolve())
    except (ValueError, OSError):
        return None
    return path


def _is_file(text: str) -> bool:
    """True if ``text`` names an existing file; content too long for a path is not one."""
    try:
        return Path(text).is_file()
    except OSError:  # e.g. "File name too long"
        return False


def _scenario_record(name: str, source: str | Path | bytes) -> ScenarioRecord:
    if isinstance(source, bytes):
        return ScenarioRecord(sha256_hex(source), None)
    is_file = isinstance(source, Path) or ("\n" not in source and _is_file(source))
    if not is_file:
        return ScenarioRecord(sha256_hex(str(source)), None)
    try:
        return ScenarioRecord(sha256_file(Path(source)), Path(source).as_posix())
    except OSError as exc:
        raise ManifestError(f"scenario {name!r}: cannot read {source}: {exc}") from exc


def _seed(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        tolist = getattr(value, "tolist", None)
        value = tolist() if callable(tolist) else value
    if isinstance(value, bool) or not isinstance(value, int):
        raise ManifestError(f"seeds: {value!r} is not an integer")
    return value


def _field(data: Mapping[str, Any], key: str, kind: type | tuple[type, ...]) -> Any:
    if key not in data:
        raise ManifestError(f"field {key!r} is missing")
    value = data[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if (isinstance(value, bool) and bool not in kinds) or not isinstance(value, kinds):
        names = " or ".join("null" if k is type(None) else k.__name__ for k in kinds)
        raise ManifestError(f"field {key!r} must be {names}, got {type(value).__name__}")
    return value


def _optional_str(data: Mapping[str, Any], key: str) -> str | None:
    value = data.get(key)
    if value is not None and not isinstance(value, str):
        raise ManifestError(f"field {key!r} must be str or null, got {type(value).__name__}")
    return value


def _job(value: Any) -> dict[str, Any]:
    """The job record's shape (its content is validated by :mod:`iapf.jobs.config`)."""
    if (
        not isinstance(value, dict)
        or set(value) != {"kind", "config"}
        or not isinstance(value["kind"], str)
        or not isinstance(value["config"], dict)
    ):
        raise ManifestError("field 'job' must hold exactly 'kind' (string) and 'config' (object)")
    return value


def _parse_manifest(data: Any) -> Manifest:
    if not isinstance(data, dict):
        raise ManifestError("the manifest must be a JSON object")
    schema = _field(data, "schema_version", int)
    if schema != SCHEMA_VERSION:
        raise ManifestError(
            f"schema_version {schema} is not supported (this iapf reads {SCHEMA_VERSION})"
        )
    job = _job(_field(data, "job", dict))
    seeds = _field(data, "seeds", list)
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise ManifestError("field 'seeds' must be a list of integers")
    files: dict[str, FileRecord] = {}
    for rel, rec in _field(data, "files", dict).items():
        if not plain_relative(rel) or rel == MANIFEST_NAME:
            raise ManifestError(f"field 'files': {rel!r} is not a path inside the folder")
        if (
            not isinstance(rec, dict)
            or not isinstance(rec.get("sha256"), str)
            or not isinstance(rec.get("size"), int)
        ):
            raise ManifestError(f"field 'files.{rel}' must hold 'sha256' (string) and 'size'")
        files[rel] = FileRecord(sha256=rec["sha256"], size=rec["size"])
    scenarios: dict[str, ScenarioRecord] = {}
    for name, rec in _field(data, "scenarios", dict).items():
        if not isinstance(rec, dict) or not isinstance(rec.get("sha256"), str):
            raise ManifestError(f"field 'scenarios.{name}' must hold 'sha256' (string)")
        source = rec.get("source")
        scenarios[name] = ScenarioRecord(rec["sha256"], source if isinstance(source, str) else None)
    try:
        tolerance = Tolerance.from_json(_field(data, "tolerance", dict))
    except ManifestError as exc:
        raise ManifestError(f"field 'tolerance': {exc}") from exc
    return Manifest(
        schema_version=schema,
        created_utc=str(data.get("created_utc", "")),
        iapf_version=_field(data, "iapf_version", str),
        git_commit=_field(data, "git_commit", (str, type(None))),
        git_dirty=_field(data, "git_dirty", (bool, type(None))),
        source_sha256=_optional_str(data, "source_sha256"),
        python=_field(data, "python", str),
        packages=dict(_field(data, "packages", dict)),
        platform=dict(_field(data, "platform", dict)),
        job=job,
        scenarios=scenarios,
        parameters_sha256=_field(data, "parameters_sha256", str),
        parameters=dict(_field(data, "parameters", dict)),
        seeds=tuple(seeds),
        tolerance=tolerance,
        files=files,
    )
