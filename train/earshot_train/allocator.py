"""A memory allocator that keeps what it frees, for PyTorch on the CPU.

Training allocates and frees activations of some hundred megabytes every step. glibc's
malloc serves such sizes with fresh mmap()s and returns them on free, so every step
faults in and zeroes gigabytes of pages again: measured here, one elementwise op on a
[92160][500] tensor took 360 ms with glibc, 29 ms with transparent huge pages and 7 ms
with jemalloc keeping its pages; TSNN-GCCFB trained at 101 frames/s, 420 and 465. The
allocator is chosen when a process starts, so train.py re-executes itself once with it:
jemalloc (Debian's libjemalloc2, scripts/install-deps.sh train) where installed, else
glibc with transparent huge pages for large blocks. EARSHOT_TRAIN_ALLOCATOR=system keeps
the default. Standard library only: this runs before PyTorch is imported.
"""

import glob
import os
import sys

VARIABLE = "EARSHOT_TRAIN_ALLOCATOR"
# Keep freed pages (never purge them): the process stays at its peak, a few GB.
JEMALLOC_CONF = "retain:true,dirty_decay_ms:-1,muzzy_decay_ms:-1"


def jemalloc_library():
    found = sorted(glob.glob("/usr/lib/*/libjemalloc.so.2") + glob.glob("/usr/lib/libjemalloc.so.2"))
    return found[0] if found else None


def environment_for(choice, environ):
    """The environment that runs a process on `choice` ("jemalloc", "thp", "system")."""
    env = dict(environ)
    # Whatever this process itself was started with is undone first.
    preload = [p for p in env.pop("LD_PRELOAD", "").split() if "libjemalloc" not in p]
    if preload:
        env["LD_PRELOAD"] = " ".join(preload)
    if env.get("MALLOC_CONF") == JEMALLOC_CONF:
        del env["MALLOC_CONF"]
    tunables = [t for t in env.pop("GLIBC_TUNABLES", "").split(":")
                if t and t != "glibc.malloc.hugetlb=1"]
    if tunables:
        env["GLIBC_TUNABLES"] = ":".join(tunables)
    env[VARIABLE] = choice
    if choice == "jemalloc":
        env["LD_PRELOAD"] = " ".join(p for p in (jemalloc_library(), env.get("LD_PRELOAD")) if p)
        env["MALLOC_CONF"] = JEMALLOC_CONF
    elif choice == "thp":
        env["GLIBC_TUNABLES"] = ":".join(tunables + ["glibc.malloc.hugetlb=1"])
    return env


def best_choice():
    return "jemalloc" if jemalloc_library() else "thp"


def reexec_with_fast_allocator():
    """Re-executes this script on the fastest allocator there is, unless it already runs
    on one or EARSHOT_TRAIN_ALLOCATOR says which (then nothing happens)."""
    if os.environ.get(VARIABLE):
        return
    env = environment_for(best_choice(), os.environ)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable] + sys.argv, env)


def in_use():
    return os.environ.get(VARIABLE, "system")
