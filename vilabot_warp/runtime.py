"""The process settings every entry point starts with: offline, and quiet unless asked.

``configure_process()`` is called first thing by ``vilabot`` (``vilabot_warp.cli.main``),
``train/rsl_train.py`` and the ``kernels/bench_*.py`` scripts, before Taichi, Warp, torch or the
sentence model are imported. It only sets environment variables (and Python's warning filter),
so it is cheap, it is safe to call twice, and worker processes (``spawn``) inherit it.

- Nothing phones home: Taichi skips its version check (otherwise ``ti.init`` asks a server), and
  the Hugging Face libraries stay offline (the sentence model comes from an installed package).
- Quiet: a user sees only what concerns them. Library banners ("[Taichi] version ...", "Starting
  on arch=x64", Warp's "Could not find or load the NVIDIA CUDA driver"), weight-loading bars and
  library warnings are off; ``verbose=True`` (``--verbose``) brings them back. The banners that
  Taichi and Warp print when they start are silenced where they start (``init_taichi``,
  ``init_warp`` in ``vilabot_warp.sensors``), which ask ``verbose()``.
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings

#: Set to "1" by ``configure_process(verbose=True)``; read by ``verbose()`` (and by child processes).
VERBOSE_ENV = "VILABOT_VERBOSE"

# Forced, whatever the caller's shell says: the design promises that nothing phones home.
OFFLINE = {
    "TI_SKIP_VERSION_CHECK": "ON",
    "HF_HUB_OFFLINE": "1",
    "TRANSFORMERS_OFFLINE": "1",
}

# Defaults only: a user who sets one of these on purpose keeps it.
QUIET = {
    "HF_HUB_DISABLE_PROGRESS_BARS": "1",  # also transformers' "Loading weights" bar
    "TRANSFORMERS_VERBOSITY": "error",
    "TRANSFORMERS_NO_ADVISORY_WARNINGS": "1",
    "ENABLE_TAICHI_HEADER_PRINT": "0",  # "[Taichi] version 1.7.4, llvm ..."
}


# One torch (OpenMP) thread unless the user says otherwise. The env's tensors are a few hundred
# kB a step, far too small to split, and a second thread that spins waiting for its share stalls
# the first whenever anything else runs on the cores: measured on the 2-core VM with other jobs
# running, `vilabot skill-eval --skill place_obj --split test --episodes 11` took 76 s with one
# thread and 271 s with two, the same episodes. Scripts that train a network set their own
# count (``torch.set_num_threads``), which this default does not override.
THREADS = {"OMP_NUM_THREADS": "1"}


def configure_process(verbose: bool = False) -> None:
    """Set the process environment for a run of one of the kit's commands; see the module doc."""
    set_offline()
    for key, value in THREADS.items():
        os.environ.setdefault(key, value)
    if verbose:
        os.environ[VERBOSE_ENV] = "1"
        return
    os.environ.pop(VERBOSE_ENV, None)
    for key, value in QUIET.items():
        os.environ.setdefault(key, value)
    # Libraries' deprecation and user warnings are not the user's business; ours still show.
    warnings.simplefilter("ignore")
    warnings.filterwarnings("default", module=r"vilabot_warp(\.|$)")


def set_offline() -> None:
    """The settings that keep Taichi and the Hugging Face libraries off the network.

    Part of ``configure_process``; ``init_taichi`` calls it too, for library users (a notebook,
    a test) who never went through an entry point.
    """
    os.environ.update(OFFLINE)
    # Taichi says "Graphical python shell detected, using wrapped sys.stdout" when sys.stdout is
    # not the console's, which is so while init_taichi redirects its banner; that buffer is
    # only for print() inside kernels, which the kit does not use.
    os.environ.setdefault("TI_ENABLE_PYBUF", "0")


def verbose() -> bool:
    """Whether library banners and start-up messages should be shown (``--verbose``)."""
    return os.environ.get(VERBOSE_ENV, "") == "1"


@contextlib.contextmanager
def quiet_native_stderr():
    """Send file descriptor 2 to /dev/null for the block, unless ``verbose()``.

    Warp's native library writes its CUDA-driver warning straight to the C-level stderr during
    ``wp.init()``, past Python's ``sys.stderr``; only the descriptor itself can silence it.
    Errors still surface: Warp raises them as Python exceptions after the block.
    """
    if verbose():
        yield
        return
    sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no descriptor 2 at all: nothing to silence
        saved = None
    if saved is None:
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


@contextlib.contextmanager
def stdout_banners_hidden():
    """Send what a library prints on stdout while it starts to stderr when verbose, else nowhere.

    Never to stdout: it carries results (``--json``).
    """
    if verbose():
        with contextlib.redirect_stdout(sys.stderr):
            yield
        return
    with open(os.devnull, "w") as sink, contextlib.redirect_stdout(sink):
        yield


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else the platform's guess. Benchmarks record it:
    the same 2-core VM has run on different host CPUs, and their speeds differ."""
    import platform

    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()
