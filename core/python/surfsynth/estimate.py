"""Face count, memory and time that a request implies, known before any work starts.

The model is calibrated on scripts/bench/bench.py runs (2-core x86-64, granite, K = 4; see docs/design.md, "Exact
fast search"): peak resident memory grew by about 1.6 KB per finest face (1.7 GB at 1.1M faces), and each
candidate face of the sample costs about 1.2 KB for its vectors and search index plus 0.64 KB for each of the
up to 4 masked indexes a mesh with boundaries gets. Sampling cost about 65 us per finest face on one thread
with up to 48k candidates (128 px), growing as the 0.8 power of the candidate count beyond and as the 1.2
power of the face count beyond 262k; two threads gave 1.5x. Treat the figures as estimates: they guide the
panel and refuse requests that cannot fit, they are not promises.

search="coherent" has its own model (calibrated on scripts/bench/bench.py --huge and the standard
case): its cost per face does not depend on the sample, each candidate costs a little time and memory
for the principal directions, the k-d tree and its k-coherence set."""
from __future__ import annotations

import math
import os

from ._validate import check_choice, check_int, check_levels
from .limits import DEFAULT_LEVELS, DEFAULT_SEARCH, MAX_THREADS, default_max_size


BASE_MB = 100.0
BYTES_PER_FINEST_FACE = 1600.0
BYTES_PER_CANDIDATE = 1200.0 + 4 * 640.0
SECONDS_PER_FACE_AT_48K = 6.5e-5
CANDIDATE_EXPONENT = 0.8
FACE_EXPONENT = 1.2
PARALLEL_EFFICIENCY = 0.5
# search="coherent"
COHERENT_BYTES_PER_FINEST_FACE = 350.0   # --huge: 1.72 GB at 4.46M finest faces
COHERENT_BYTES_PER_CANDIDATE = 400.0
# The pyramids and sampling per finest face on one thread. Measured on 2 cores: the standard benchmark
# (4,096 base, 262k finest) synthesis 4.2 s, estimated 4.7 s; the demo's Suzanne (1,456 base, 93k
# finest) 1.8 s, estimated 1.7 s; spot at 130,000 base faces (2.1M finest) 30.3 s, estimated 36.4 s.
COHERENT_SECONDS_PER_FACE = 2.8e-5
COHERENT_SECONDS_PER_CANDIDATE = 2.0e-6
COHERENT_PARALLEL_EFFICIENCY = 0.6


# The surface side (remeshing and subdivision; the remesher's runs are mostly serial, so no parallel
# share): a fixed part (the runs below 20,000 faces, the closest-point trees), a part per base face, per
# finest face (the butterfly levels) and per input face. Measured with scripts/bench/bench_forecast.py (levels 3):
# spot (5,856 faces) at 4,096 / 30,000 / 130,000 base faces 4.5 / 3.9 / 10.9 s, estimated 3.4 / 5.3 /
# 13.1 s; the bunny (69,451 faces) at 4,096 / 30,000 15.1 / 7.9 s, estimated 10.2 / 12.1 s.
SURFACE_SECONDS = 3.0
SURFACE_SECONDS_PER_BASE_FACE = 6.5e-5
SURFACE_SECONDS_PER_FINEST_FACE = 5.0e-7
SURFACE_SECONDS_PER_INPUT_FACE = 1.0e-4


def surface_seconds(base_faces, finest_faces, input_faces):
    """The forecast of remeshing `input_faces` faces to `base_faces` and subdividing to `finest_faces`."""
    return (SURFACE_SECONDS + base_faces * SURFACE_SECONDS_PER_BASE_FACE + finest_faces * SURFACE_SECONDS_PER_FINEST_FACE
            + input_faces * SURFACE_SECONDS_PER_INPUT_FACE)


def available_memory_mb():
    """MemAvailable from /proc/meminfo (Linux), else None."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def candidate_count(sample_size):
    """Eligible analysis faces of the finest level over both grids (about 2 * 0.9 * sqrt(3) m^2)."""
    return int(2 * 0.9 * math.sqrt(3.0) * sample_size**2)


def estimate(base_faces, levels=DEFAULT_LEVELS, sample_size=None, threads=None, search=DEFAULT_SEARCH, input_faces=0):
    """Returns finest_faces, memory_mb and seconds for base_faces faces of G0 and a sample of
    sample_size px (None: the side the search keeps by default), for the given search ("coherent", or
    the exact "fast" / "exhaustive"). input_faces: the mesh's own face count, for the remeshing's
    share (0: no surface side, as on a plane; seconds then leave it out)."""
    base_faces = check_int("base_faces", base_faces, 1)
    levels = check_levels(levels)
    check_choice("search", search, ("coherent", "fast", "exhaustive"))
    sample_size = check_int("sample_size", default_max_size(search) if sample_size is None else sample_size, 1)
    threads = None if threads is None else check_int("threads", threads, 1, MAX_THREADS)
    input_faces = check_int("input_faces", input_faces, 0)
    finest = base_faces * 4 ** (levels - 1)
    surface = surface_seconds(base_faces, finest, input_faces) if input_faces else 0.0
    cores = threads or os.cpu_count() or 1
    candidates = candidate_count(sample_size)
    if search == "coherent":
        memory = BASE_MB + (finest * COHERENT_BYTES_PER_FINEST_FACE + candidates * COHERENT_BYTES_PER_CANDIDATE) / 2**20
        speed = 1 + COHERENT_PARALLEL_EFFICIENCY * (cores - 1)
        seconds = surface + (finest * COHERENT_SECONDS_PER_FACE + candidates * COHERENT_SECONDS_PER_CANDIDATE) / speed
        return {"finest_faces": finest, "memory_mb": round(memory, 1), "seconds": round(seconds, 1),
                "available_mb": available_memory_mb()}
    memory = BASE_MB + finest * BYTES_PER_FINEST_FACE / 2**20 + candidates * BYTES_PER_CANDIDATE / 2**20
    per_face = SECONDS_PER_FACE_AT_48K * max(1.0, candidates / 48000.0) ** CANDIDATE_EXPONENT
    speed = 1 + PARALLEL_EFFICIENCY * (cores - 1)
    per_face *= max(1.0, finest / 262144.0) ** (FACE_EXPONENT - 1.0)
    seconds = surface + finest * 4 / 3 * per_face / speed
    return {"finest_faces": finest, "memory_mb": round(memory, 1), "seconds": round(seconds, 1),
            "available_mb": available_memory_mb()}


def check_fits(base_faces, levels, sample_size, threads=None, search=DEFAULT_SEARCH, input_faces=0):
    """Raises ValueError, before any work, when the request would not fit in the available memory."""
    e = estimate(base_faces, levels, sample_size, threads, search, input_faces)
    available = e["available_mb"]
    if available is not None and e["memory_mb"] > 0.85 * available:
        raise ValueError(
            f"these settings imply {e['finest_faces']:,} finest faces and about {e['memory_mb']:,.0f} MB, more than "
            f"the {available:,.0f} MB available: lower the scale, the levels or base_faces")
    return e

