"""MJCF models shipped with the package (declared as package data)."""

from __future__ import annotations

import pathlib
from importlib import resources

__all__ = ["asset_path"]


def asset_path(name: str = "slider.xml") -> pathlib.Path:
    """Filesystem path of a shipped asset, from a source tree or an installed wheel."""
    path = resources.files(__name__).joinpath(name)
    if not path.is_file():
        available = sorted(p.name for p in resources.files(__name__).iterdir()
                           if p.name.endswith(".xml"))
        raise FileNotFoundError(f"name: no asset {name!r} in package {__name__!r}; "
                                f"available: {available}")
    return pathlib.Path(str(path))
