"""The benchmarks' own environment for their peers (gpytoolbox, pymeshlab, pymeshfix): a virtual
environment under ~/.cache/surfsynth/bench-env ($SURFSYNTH_CACHE), pinned versions, made on first use.
The core never uses these packages; a benchmark calls ensure() first and is re-run there."""
import importlib.util
import os
import subprocess
import sys

import script_env

ENV = os.path.join(os.environ.get("SURFSYNTH_CACHE") or os.path.expanduser("~/.cache/surfsynth"), "bench-env")
NUMPY = "numpy==2.4.6"


def ensure(modules, packages, name):
    """Returns when every module in `modules` imports; otherwise installs `packages` (pip
    requirements) into the environment and re-runs the calling script there, exiting with its code."""
    if all(importlib.util.find_spec(m) is not None for m in modules):
        return
    python = os.path.join(ENV, "bin", "python")
    if os.environ.get("SURFSYNTH_BENCH_ENV"):
        raise SystemExit(f"{name}: {', '.join(modules)} do not import in {ENV}")
    if not os.path.exists(python):
        subprocess.run(["/usr/bin/python3", "-m", "venv", ENV], check=True)
    missing = subprocess.run([python, "-c", "import importlib.util, sys; sys.exit(any(importlib.util.find_spec(m) "
                              "is None for m in sys.argv[1:]))", *modules]).returncode
    if missing:
        print(f"{name}: installing {' '.join([NUMPY, *packages])} into {ENV}", file=sys.stderr)
        subprocess.run([python, "-m", "pip", "install", "--quiet", NUMPY, *packages], check=True)
    env = dict(os.environ, SURFSYNTH_BENCH_ENV="1")
    env["PYTHONPATH"] = os.pathsep.join(p for p in [script_env.BUILD_PYTHON, env.get("PYTHONPATH")] if p)
    sys.exit(subprocess.run([python, *sys.argv], env=env).returncode)
