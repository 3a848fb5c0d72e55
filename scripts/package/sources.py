"""Released sources of what the cross builds compile, fetched from Debian's archive and checked.

Debian's source packages carry the upstream release as `<name>_<version>.orig.tar.*`; the pool serves
them to any machine that reaches Debian's registry. The same versions as Debian 12's binary packages
where it has them (the native build links those), Debian 13's for CPython 3.13.
"""
import hashlib
import os
import pathlib
import shutil
import tarfile
import urllib.request

POOL = "http://deb.debian.org/debian/pool/main"
CACHE = pathlib.Path(os.environ.get("SURFSYNTH_CACHE") or pathlib.Path.home() / ".cache" / "surfsynth")

# name: (pool path, sha256, top folder inside the tarball)
SOURCES = {
    "onetbb": ("o/onetbb/onetbb_2021.8.0.orig.tar.xz",
               "7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef", "oneTBB-2021.8.0"),
    "openmesh": ("o/openmesh/openmesh_9.0.orig.tar.gz",
                 "4df84295f5cca86b1ae8bfee8ff4db5efb6850e4e5b571ad0199147176dea796", "OpenMesh-9.0.0"),
    "eigen3": ("e/eigen3/eigen3_3.4.0.orig.tar.bz2",
               "b4c198460eba6f28d34894e3a5710998818515104d6e74e5cc331ce31e46e626", "eigen-3.4.0"),
    "googletest": ("g/googletest/googletest_1.12.1.orig.tar.gz",
                   "81964fe578e9bd7c94dfdb09c8e4d6e6759e19967e397dbea48d1c10e45d0df2", "googletest-release-1.12.1"),
    "python3.11": ("p/python3.11/python3.11_3.11.2.orig.tar.gz",
                   "2411c74bda5bbcfcddaf4531f66d1adc73f247f529aee981b029513aefdbf849", "Python-3.11.2"),
    "python3.13": ("p/python3.13/python3.13_3.13.5.orig.tar.xz",
                   "93e583f243454e6e9e4588ca2c2662206ad961659863277afcdb96801647d640", "Python-3.13.5"),
}


def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def tarball(name):
    """The checked tarball of source `name` in the cache, downloaded when missing."""
    pool_path, sha256, _ = SOURCES[name]
    path = CACHE / "src" / os.path.basename(pool_path)
    if path.is_file() and _sha256(path) == sha256:
        return path
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(path.suffix + ".part")
    with urllib.request.urlopen(f"{POOL}/{pool_path}", timeout=120) as response, open(partial, "wb") as f:
        shutil.copyfileobj(response, f)
    found = _sha256(partial)
    if found != sha256:
        partial.unlink()
        raise SystemExit(f"sources: {pool_path} has sha256 {found}, expected {sha256}")
    partial.replace(path)
    return path


def source_tree(name):
    """The extracted source tree of `name` (extracted once into the cache)."""
    top = SOURCES[name][2]
    root = CACHE / "src" / "trees"
    tree = root / top
    stamp = root / f"{top}.complete"
    if not stamp.is_file():
        shutil.rmtree(tree, ignore_errors=True)
        root.mkdir(parents=True, exist_ok=True)
        with tarfile.open(tarball(name)) as archive:
            if hasattr(tarfile, "data_filter"):  # Python 3.11.4+: refuse links and paths out of root
                archive.extractall(root, filter="data")
            else:
                archive.extractall(root)
        if not tree.is_dir():
            raise SystemExit(f"sources: {name}'s tarball has no {top}/")
        stamp.write_text("")
    return tree
