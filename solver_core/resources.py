"""Where the package's shipped files are: wings, params files, the bundled table, reference data.

The files live in the repository's ``config/`` and ``data/`` folders; an install carries them to
``<prefix>/share/flutter_ros/`` (setup.py ``data_files``), where ``<prefix>`` is the virtual
environment of a ``pip install .`` or ``install/flutter_ros`` of a colcon build. The root that
holds them is found from where this module itself was imported, never from the working directory
or an environment variable, so the code and the data it finds always come from the same
installation:

- the source tree (or an editable install of it): ``solver_core/`` sits beside
  ``package.xml`` and ``setup.py``;
- an installed package: ``solver_core/`` sits in ``<prefix>/lib/pythonX.Y/site-packages/``, and
  the files in ``<prefix>/share/flutter_ros/``.
"""
from __future__ import annotations

import os
from pathlib import Path

from solver_core.errors import InputError

__all__ = ["PACKAGE", "ResourceError", "share_root", "share_path", "config_path", "data_path",
           "resolve_user_path"]

#: The ROS package (and share/ folder) name.
PACKAGE = "flutter_ros"

_HERE = Path(__file__).resolve().parent


class ResourceError(InputError):
    """A shipped file is missing: the installation is incomplete."""


def _candidates() -> list[Path]:
    source_root = _HERE.parent
    roots = []
    if (source_root / "package.xml").is_file() and (source_root / "setup.py").is_file():
        roots.append(source_root)
    # <prefix>/lib/pythonX.Y/site-packages/solver_core -> <prefix>/share/flutter_ros
    if len(_HERE.parents) > 3:
        roots.append(_HERE.parents[3] / "share" / PACKAGE)
    return roots


def share_root() -> Path:
    """The folder holding ``config/`` and ``data/`` of this installation (see the module doc).

    Raises :class:`ResourceError` naming the places looked at when there is none."""
    roots = _candidates()
    for root in roots:
        if (root / "config").is_dir():
            return root
    raise ResourceError("flutter_ros: the package's shared files (config/, data/) were not found "
                        "in " + " or ".join(str(r) for r in roots) + ": incomplete installation")


def share_path(*parts: str) -> Path:
    """``share_root() / parts``; :class:`ResourceError` when that file or folder is missing."""
    path = share_root().joinpath(*parts)
    if not path.exists():
        raise ResourceError(f"flutter_ros: shipped file {'/'.join(parts)} is missing from "
                            f"{share_root()}: incomplete installation")
    return path


def config_path(*parts: str) -> Path:
    """A shipped file under ``config/`` (wings, params files)."""
    return share_path("config", *parts)


def data_path(*parts: str) -> Path:
    """A shipped file under ``data/`` (the bundled table, Nastran reference data)."""
    return share_path("data", *parts)


def resolve_user_path(value: str | os.PathLike) -> Path:
    """The file a user-given path names: as given when it exists (absolute, or relative to the
    working directory); else a relative path under :func:`share_root` when it exists there (so
    ``config/wings/X.yaml`` or ``data/tables/X.npz`` in a params file work from any working
    directory); else as given, for the caller to report as not found."""
    path = Path(value)
    if path.exists() or path.is_absolute():
        return path
    try:
        shipped = share_root() / path
    except ResourceError:
        return path
    return shipped if shipped.exists() else path
