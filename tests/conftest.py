"""Suite-wide settings: nothing phones home, and Warp's kernel cache is shared between runs."""

import os
from pathlib import Path

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("WARP_CACHE_PATH", str(Path(__file__).resolve().parents[1] / ".warp_cache"))
os.environ.setdefault("MPLBACKEND", "Agg")
# One torch thread per test process, as the kit's entry points (runtime.THREADS): `make test`
# runs two xdist workers on two cores, and a second spinning thread in each only slows them.
os.environ.setdefault("OMP_NUM_THREADS", "1")
