"""What a re-run may read: the bundled scenes and files inside the folder it was given."""

from __future__ import annotations

from pathlib import Path
from typing import Final

from iapf.core.errors import IapfError
from iapf.jobs.config import JobConfig
from iapf.provenance.manifest import MANIFEST_NAME
from iapf.world.assets import scenarios_dir
from iapf.world.scenario import bundled_scenarios


class InputOutsideError(IapfError):
    """A recorded input file outside the recorded folder and the bundled scenes."""


#: The configuration fields that name scenario files or folders.
INPUT_FIELDS: Final = ("scenario", "scenarios", "scenario_dirs", "envs")


def check_inputs_inside(config: JobConfig, original: Path) -> None:
    """Refuse a recorded input file outside ``original`` and the bundled scenes, unread.

    A manifest is data from elsewhere: the paths it records are read only when they lie
    inside the folder the user named, or among the bundled scenario files, so a
    tampered manifest cannot make ``reproduce`` open (and quote) any other file.

    Raises
    ------
    InputOutsideError
        Naming the manifest field and the path, never the file's content.
    """
    allowed = (original.resolve(), scenarios_dir().resolve())
    bundled = {p.stem.upper() for p in bundled_scenarios()}
    for name in INPUT_FIELDS:
        value = getattr(config, name, None)
        for text in (value,) if isinstance(value, str) else value or ():
            path = Path(text)
            if text.upper() in bundled and len(path.parts) == 1 and not path.exists():
                continue
            if not any(path.resolve().is_relative_to(folder) for folder in allowed):
                raise InputOutsideError(
                    f"{original / MANIFEST_NAME}: job.config.{name}: {text!r} lies outside "
                    f"{original} and the bundled scenes; reproduce reads no file outside the "
                    "folder it was given (copy the scenario into it, or use --compare-only)"
                )
