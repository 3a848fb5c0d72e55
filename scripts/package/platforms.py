"""The platforms the add-on ships for, and the CPython versions of the Blenders that run there.

One row per Blender platform: the name Blender's extension manifest uses, the Zig target the native
core is cross-built for, and the wheel's platform tag. Every other script reads this table.
"""
from dataclasses import dataclass

# Blender 4.2 - 5.0 bundle CPython 3.11, Blender 5.1 and later CPython 3.13.
PYTHONS = ("3.11", "3.13")


@dataclass(frozen=True)
class Platform:
    name: str         # Blender's platform name (manifest `platforms`, the extension zip's suffix)
    zig_target: str   # `zig cc -target`: architecture, OS with its oldest version, ABI
    wheel_tag: str    # the wheel's platform tag (PEP 425)
    system: str       # "linux", "windows" or "macos"

    def extension_suffix(self, python):
        """The native module's file suffix for CPython `python` ("3.11"), as that platform's
        importlib expects it (importlib.machinery.EXTENSION_SUFFIXES[0] there)."""
        abi = "".join(python.split("."))
        if self.system == "windows":
            return f".cp{abi}-win_amd64.pyd"
        if self.system == "macos":
            return f".cpython-{abi}-darwin.so"
        return f".cpython-{abi}-x86_64-linux-gnu.so"

    def wheel_tags(self, python):
        abi = "cp" + "".join(python.split("."))
        return f"{abi}-{abi}-{self.wheel_tag}"


PLATFORMS = (
    # glibc 2.28 is what official Blender Linux builds require (manylinux_2_28).
    Platform("linux-x64", "x86_64-linux-gnu.2.28", "manylinux_2_28_x86_64", "linux"),
    # MinGW ABI with the UCRT: the C runtime that CPython 3.11+ on Windows also uses.
    Platform("windows-x64", "x86_64-windows-gnu", "win_amd64", "windows"),
    # macOS 11 is the first with Apple silicon, and the oldest that Blender 4.2 still runs on.
    Platform("macos-x64", "x86_64-macos.11.0", "macosx_11_0_x86_64", "macos"),
    Platform("macos-arm64", "aarch64-macos.11.0", "macosx_11_0_arm64", "macos"),
)


def by_name(name):
    for platform in PLATFORMS:
        if platform.name == name:
            return platform
    raise SystemExit(f"unknown platform {name!r}; known: {', '.join(p.name for p in PLATFORMS)}")
