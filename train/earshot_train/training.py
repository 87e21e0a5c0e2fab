"""One optimisation step, in fp32 or in bf16 mixed precision, shared by the training loop
and the benchmark.

bf16 mixed precision: the weights (and Adam's moments) stay fp32; under
torch.autocast the matrix products and convolutions run in bf16 on the CPU's bf16 units
(AVX512_BF16, AMX), the output layer and the loss in fp32 (networks.py)."""

import contextlib
import pathlib

import torch

PRECISIONS = ("auto", "bf16", "fp32")


def blas_in_use():
    """The BLAS library PyTorch loaded ("openblas", "reference", "other"), from this
    process's memory map (Debian's libblas.so.3 is whichever alternative is installed)."""
    try:
        maps = pathlib.Path("/proc/self/maps").read_text()
    except OSError:
        return "other"
    if "/blas/libblas.so" in maps:  # (first: a preloaded reference BLAS wins)
        return "reference"
    if "openblas" in maps:
        return "openblas"
    return "other"


def warn_about_slow_blas(log):
    if blas_in_use() == "reference":
        log("train.py: PyTorch runs on the reference BLAS (Debian's libblas3), about 20x "
            "slower in fp32 than OpenBLAS: scripts/install-deps.sh train installs it")


def cpu_has_bf16():
    """Whether this CPU multiplies bf16 natively (elsewhere bf16 is emulated, and slow)."""
    try:
        flags = pathlib.Path("/proc/cpuinfo").read_text()
    except OSError:
        return False
    return " avx512_bf16" in flags or " amx_bf16" in flags


def resolve_precision(precision):
    if precision not in PRECISIONS:
        raise ValueError(f"precision '{precision}': expected one of {', '.join(PRECISIONS)}")
    if precision == "auto":
        return "bf16" if cpu_has_bf16() else "fp32"
    return precision


def autocast(precision):
    if precision == "bf16":
        return torch.autocast("cpu", dtype=torch.bfloat16)
    return contextlib.nullcontext()


def loss_of(model, x, y, stage1, form=None):
    """MSE in fp32. Stage 1: the latent per-band likelihood against the frame's likelihood.
    form: None for the network's own choice, "conv" or "matrix" (TSNN) to force one."""
    prefix = {None: "", "conv": "reference_", "matrix": "matrix_"}[form]
    if stage1:
        z = getattr(model, prefix + "latent")(x)
        return torch.mean((z.float() - y[:, :, None]) ** 2)
    out = getattr(model, prefix + "forward")(x)
    return torch.mean((out.float() - y) ** 2)


def step(model, optimizer, x, y, stage1, precision, form=None):
    """One Adam step on the batch (x, y); returns the loss."""
    optimizer.zero_grad(set_to_none=True)
    with autocast(precision):
        loss = loss_of(model, x, y, stage1, form)
    loss.backward()
    optimizer.step()
    return loss.item()
