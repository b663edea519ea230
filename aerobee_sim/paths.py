"""Where the package's configuration files are, in a checkout, a pip install and a colcon install."""
from __future__ import annotations

import os
import sys
from pathlib import Path

PACKAGE = 'aerobee_sim'


def config_dir() -> Path:
    """Directory holding vehicle/, scenarios/, aero/ and the node parameter files.

    Looked up in this order: ``$AEROBEE_SIM_CONFIG``; the source checkout (``config/`` beside the
    package, which is what an editable pip install sees); the ament index share directory (a colcon
    install); ``<prefix>/share/aerobee_sim/config`` (a plain pip install).
    """
    env = os.environ.get('AEROBEE_SIM_CONFIG')
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parent.parent / 'config'
    if (checkout / 'vehicle').is_dir():
        return checkout
    try:
        from ament_index_python.packages import get_package_share_directory
        share = Path(get_package_share_directory(PACKAGE)) / 'config'
        if share.is_dir():
            return share
    except Exception:  # noqa: BLE001 - ament index absent or package not registered
        pass
    return Path(sys.prefix) / 'share' / PACKAGE / 'config'


#: The shipped files a name may stand for, by folder of ``config_dir()``.
SHIPPED_KINDS = {'scenarios': 'scenario', 'dispersions': 'dispersion file'}


def shipped_names(kind: str) -> list[str]:
    """Names of the shipped YAML files of ``config_dir() / kind`` (``'scenarios'``, ...)."""
    return sorted(p.stem for p in (config_dir() / kind).glob('*.yaml'))


def resolve_input(name: str | Path, kind: str) -> Path:
    """The file ``name`` stands for: a path that exists, else a relative path under the
    package's ``config_dir() / kind`` or ``config_dir()`` (``'scenarios/body_1hz.yaml'``), else
    the shipped file of that name in ``config_dir() / kind`` (``'nonrolling_1hz'``,
    ``'aerobee150a.yaml'``).

    The one resolver of the command line and the Python API. Neither: ConfigError naming what
    was searched, with the closest shipped name (or file beside the given path) as a hint.
    """
    import difflib

    from aerobee_sim.errors import ConfigError
    path = Path(name)
    if path.exists():
        return path
    folder = config_dir() / kind
    if not path.is_absolute():
        for candidate in (folder / path, config_dir() / path):
            if candidate.is_file():
                return candidate
    bare = len(path.parts) == 1
    stem = path.stem if path.suffix in ('.yaml', '.yml') else path.name
    if bare and (folder / f'{stem}.yaml').exists():
        return folder / f'{stem}.yaml'
    shipped = shipped_names(kind)
    close = difflib.get_close_matches(stem, shipped, n=1)
    hint = f'; did you mean {close[0]!r}?' if close else ''
    if not bare and path.parent.is_dir():
        beside = sorted(p.name for p in path.parent.glob('*.y*ml'))
        near = difflib.get_close_matches(path.name, beside, n=1)
        if near:
            hint = f'; did you mean {str(path.parent / near[0])!r}?'
    what = SHIPPED_KINDS.get(kind, kind)
    raise ConfigError(f'{name}: no such file, nor a shipped {what} of that name '
                      f'({", ".join(shipped)}){hint}')
