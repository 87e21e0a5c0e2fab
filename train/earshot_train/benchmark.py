"""Training speed: frames per second of full training steps (forward, backward, Adam) on a
fixed synthetic batch, for `train.py --benchmark ARCH`."""

import os
import subprocess
import sys
import time

import numpy as np
import torch

from . import allocator, networks, training

REFERENCE_BLAS = "/usr/lib/x86_64-linux-gnu/blas/libblas.so.3"  # Debian's libblas3


def frames_per_second(arch, precision, form="matrix", batch=256, seconds=20.0, threads=2,
                      stage1=False):
    """Median over timed steps after three warm-up steps, of batch / step time."""
    torch.manual_seed(1)
    torch.set_num_threads(threads)
    model = networks.make(arch)
    model.train()
    shape = (batch, networks.PAIRS, networks.BANDS, networks.DELAYS)
    if model.feature_kind == "gcc":
        shape = (batch, networks.PAIRS, networks.DELAYS)
    rng = np.random.default_rng(1)
    x = torch.from_numpy(rng.uniform(-0.2, 0.6, shape).astype(np.float32))
    y = torch.from_numpy(rng.uniform(0, 1, (batch, networks.AZIMUTHS)).astype(np.float32))
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-4)
    if not hasattr(model, "matrix_forward"):
        form = None  # MLP and CNN have one form only
    times = []
    started = time.monotonic()
    for k in range(1000):
        t = time.monotonic()
        training.step(model, optimizer, x, y, stage1, precision, form)
        if k >= 3:
            times.append(time.monotonic() - t)
        if time.monotonic() - started > seconds and len(times) >= 3:
            break
    return batch / float(np.median(times))


def compare(arch, batch, seconds, threads):
    """Today's training (convolutions, fp32, the reference BLAS of a fresh Debian) beside
    each speed-up alone and together, each in its own process (the BLAS is chosen when
    the process loads it). Returns the rows printed."""
    best = allocator.best_choice()
    configurations = [("conv", "fp32", "reference BLAS (libblas3)", True, "system"),
                      ("conv", "fp32", "OpenBLAS", False, "system"),
                      ("matrix", "fp32", "OpenBLAS", False, "system"),
                      ("matrix", "bf16", "oneDNN bf16", False, "system"),
                      ("conv", "fp32", "OpenBLAS", False, best),
                      ("matrix", "fp32", "OpenBLAS", False, best),
                      ("matrix", "bf16", "oneDNN bf16", False, best)]
    if arch != "tsnn":  # one form only
        configurations = [c for c in configurations if c[0] == "conv"] + \
            [("conv", "bf16", "oneDNN bf16", False, "system"),
             ("conv", "bf16", "oneDNN bf16", False, best)]
    rows = []
    print(f"| {arch} | form | precision | matrix products | allocator | frames/s |")
    print("| --- | --- | --- | --- | --- | ---: |")
    for form, precision, blas, reference_blas, memory in configurations:
        env = allocator.environment_for(memory, os.environ)
        if reference_blas:
            if not os.path.exists(REFERENCE_BLAS):
                print(f"| (skipped: no {REFERENCE_BLAS}) | | | | |")
                continue
            env["LD_PRELOAD"] = " ".join(p for p in (REFERENCE_BLAS, env.get("LD_PRELOAD")) if p)
        command = [sys.executable, sys.argv[0], "--benchmark", arch, "--form", form,
                   "--precision", precision, "--batch", str(batch), "--threads", str(threads),
                   "--benchmark-seconds", str(seconds)]
        result = subprocess.run(command, env=env, stdout=subprocess.PIPE, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"benchmark of {form} {precision} failed")
        fps = float(result.stdout.strip().splitlines()[-1].split()[0])
        rows.append((form, precision, blas, memory, fps))
        print(f"| | {form} | {precision} | {blas} | {memory} | {fps:.1f} |", flush=True)
    return rows
