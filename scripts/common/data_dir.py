"""The optional data folder of the measuring scripts: real textures, meshes and material sets.

A data folder holds any of textures/*.png, meshes/*.obj|off and materials/<name>/ (the layout of the
project's test data). It is given as --data DIR, or else by the environment variable SURFSYNTH_DATA
(SURFSYNTH_SHARED_DATA, the variable the test suite sets, is read last). Without one, the scripts use
their procedural stand-ins and say so.
"""
import os
import pathlib

ENVIRONMENT = ("SURFSYNTH_DATA", "SURFSYNTH_SHARED_DATA")


def add_argument(parser):
    """Adds --data DIR to an argparse parser."""
    parser.add_argument("--data", metavar="DIR", default=None,
                        help="data folder with textures/, meshes/, materials/ (default: $SURFSYNTH_DATA)")


def folder(given=None, sub=None):
    """The data folder (or its subfolder `sub`) as a Path, or None when none is given.

    A folder that is named (by --data or the environment) but does not exist is an error, raised as
    SystemExit with a message that says where the name came from."""
    source, value = "--data", given
    if not value:
        for name in ENVIRONMENT:
            if os.environ.get(name):
                source, value = f"${name}", os.environ[name]
                break
    if not value:
        return None
    path = pathlib.Path(value).expanduser()
    if not path.is_dir():
        raise SystemExit(f"error: the data folder {path} (from {source}) does not exist; pass --data DIR "
                         "with textures/, meshes/ or materials/ in it, or leave it out for procedural stand-ins")
    if sub is None:
        return path
    return path / sub


def missing_note(what):
    """The message for a script that falls back to procedural data."""
    return f"no data folder given (--data DIR or $SURFSYNTH_DATA): {what}"
