"""The paper's three networks (He, Motlicek, Odobez, ICRA 2018) in PyTorch.

Every hidden layer is linear (or convolution) -> batch norm -> ReLU, so that export can fold
the batch norm into the layer before it. Layer names are the tensor names of the model file
(docs/MODEL_FORMAT.md); the C++ forward pass (core/networks) follows the same order.
"""

import torch
import torch.nn.functional as F
from torch import nn

PAIRS, BANDS, DELAYS, AZIMUTHS = 6, 40, 51, 360


def _fp32_output(layer, x):
    """The output layer in fp32 even under bf16 autocast, so the loss sees full-precision
    outputs (training.py)."""
    with torch.autocast("cpu", enabled=False):
        return layer(x.float())


def _block(layer, channels, dims):
    norm = {1: nn.BatchNorm1d, 2: nn.BatchNorm2d}[dims](channels)
    return nn.Sequential(layer, norm, nn.ReLU())


class MlpGcc(nn.Module):
    """GCC-PHAT [6][51] -> three fully connected hidden layers -> sigmoid [360]."""
    architecture = "mlp-gcc"
    feature_kind = "gcc"

    def __init__(self, hidden=1000):
        super().__init__()
        self.hidden = nn.Sequential(
            _block(nn.Linear(PAIRS * DELAYS, hidden), hidden, 1),
            _block(nn.Linear(hidden, hidden), hidden, 1),
            _block(nn.Linear(hidden, hidden), hidden, 1))
        self.out = nn.Linear(hidden, AZIMUTHS)

    def forward(self, x):
        return torch.sigmoid(_fp32_output(self.out, self.hidden(x.reshape(x.shape[0], -1))))


class CnnGccfb(nn.Module):
    """GCCFB [6][40][51] as a 6-channel image -> four 5x5 stride-2 convolutions (no
    pooling: the position of a feature is the cue) -> fully connected sigmoid [360]."""
    architecture = "cnn-gccfb"
    feature_kind = "gccfb"

    def __init__(self, channels=(12, 24, 48, 96)):
        super().__init__()
        layers, previous = [], PAIRS
        for c in channels:
            layers.append(_block(nn.Conv2d(previous, c, 5, stride=2, padding=2), c, 2))
            previous = c
        self.conv = nn.Sequential(*layers)
        with torch.no_grad():
            flat = self.conv(torch.zeros(2, PAIRS, BANDS, DELAYS)).shape[1:].numel()
        self.out = nn.Linear(flat, AZIMUTHS)

    def forward(self, x):
        return torch.sigmoid(_fp32_output(self.out, self.conv(x).reshape(x.shape[0], -1)))


def _norm_relu(norm, x):
    """`norm` (BatchNorm1d or 2d) and ReLU on rows x [N][C]: the statistics over all rows, as
    the module computes them over batch and positions; running statistics updated alike.
    (ReLU in place: batch norm's backward needs its input, not its output.)"""
    if norm.training and norm.track_running_stats:
        norm.num_batches_tracked.add_(1)
    return F.relu(F.batch_norm(x, norm.running_mean, norm.running_var, norm.weight, norm.bias,
                               norm.training or not norm.track_running_stats, norm.momentum,
                               norm.eps), inplace=True)


def _to_one(layer, x):
    """A layer with one output (a 1x1 convolution to one channel) on rows x [N][C], as a
    weighted sum accumulated in fp32: a matrix product with an inner dimension of 1 is
    the slowest thing a BLAS does (its backward took a third of TSNN's step)."""
    weight = layer.weight.reshape(-1).to(x.dtype)
    return (x * weight).sum(-1, dtype=torch.float32) + layer.bias.float()


def _lower_precision_input(x):
    """Under bf16 autocast, the input cast once, before its windows are unfolded (half the
    bytes to copy) rather than after."""
    return x.to(torch.bfloat16) if torch.is_autocast_cpu_enabled() else x


def _rows(layer, x):
    """A convolution applied to its unfolded windows x [N][in * kernel]: one matrix product."""
    return F.linear(x, layer.weight.reshape(layer.out_channels, -1), layer.bias)


class TsnnGccfb(nn.Module):
    """Two-stage network. Stage 1: one subnet on every window of 5 neighbouring bands x all
    pairs and delays (a 5x51 convolution), two 1x1 layers, giving a latent 360-bin DOA
    likelihood per band position (36). Stage 2: one subnet per azimuth over 11 neighbouring
    azimuths (circular padding of 5 each side) x all band positions, one hidden layer,
    one sigmoid output.

    The layers are kept as convolutions (their weights are what export and the model file
    hold). Under bf16 autocast forward() computes them as what they are, matrix products
    over unfolded windows: stage 1 [frames x 36 positions][1530] x [1530][500], stage 2
    [frames x 360 azimuths][396] x [396][500] (matrix_forward; the same function as the
    convolutions of reference_forward, which tests/train checks), on the CPU's bf16
    matrix units."""
    architecture = "tsnn-gccfb"
    feature_kind = "gccfb"

    def __init__(self, hidden=500, band_window=5, azimuth_window=11):
        super().__init__()
        self.positions = BANDS - band_window + 1
        self.band_window = band_window
        self.azimuth_window = azimuth_window
        self.pad = azimuth_window // 2
        self.stage1 = nn.Sequential(
            _block(nn.Conv2d(PAIRS, hidden, (band_window, DELAYS)), hidden, 2),
            _block(nn.Conv2d(hidden, hidden, 1), hidden, 2),
            _block(nn.Conv2d(hidden, AZIMUTHS, 1), AZIMUTHS, 2))
        self.stage2 = nn.Sequential(
            _block(nn.Conv1d(self.positions, hidden, azimuth_window), hidden, 1),
            nn.Conv1d(hidden, 1, 1))

    def _latent_rows(self, x):
        """Stage 1 as matrix products: [frames][36 positions][360 azimuths]."""
        x = _lower_precision_input(x)
        frames = x.shape[0]
        # [frames][6][36][51][5] -> [frames][36][6][5][51]: the conv weight's (in, kh, kw) order.
        windows = x.unfold(2, self.band_window, 1).permute(0, 2, 1, 4, 3)
        h = windows.reshape(frames * self.positions, -1)
        for block in self.stage1:
            h = _norm_relu(block[1], _rows(block[0], h))
        return h.reshape(frames, self.positions, AZIMUTHS)

    def latent(self, x):
        """[batch][360 azimuths][36 band positions], in the faster form for the precision."""
        if torch.is_autocast_cpu_enabled():
            return self.matrix_latent(x)
        return self.reference_latent(x)

    def forward(self, x):
        # Measured on the 2-core machine of docs/TRAINING.md: in bf16 the matrix form is
        # 2.4x faster than fp32; in fp32 the convolutions (oneDNN) are 7 % faster than it.
        if torch.is_autocast_cpu_enabled():
            return self.matrix_forward(x)
        return self.reference_forward(x)

    def matrix_latent(self, x):
        return self._latent_rows(x).transpose(1, 2)

    def matrix_forward(self, x):
        z = self._latent_rows(x)  # [batch][positions][azimuths]
        z = torch.cat([z[:, :, -self.pad:], z, z[:, :, :self.pad]], dim=2).transpose(1, 2)
        frames = z.shape[0]
        # [frames][370 azimuths][36 positions] -> windows [frames][360][11][36]: each window's
        # 11 x 36 values lie together, so unfolding copies whole rows; the weight is
        # reordered to match ((k, in) instead of the convolution's (in, k)).
        windows = z.contiguous().unfold(1, self.azimuth_window, 1).transpose(2, 3)
        hidden, out = self.stage2
        conv = hidden[0]
        weight = conv.weight.transpose(1, 2).reshape(conv.out_channels, -1)
        h = F.linear(windows.reshape(frames * AZIMUTHS, -1), weight, conv.bias)
        h = _norm_relu(hidden[1], h)
        return torch.sigmoid(_to_one(out, h).reshape(frames, AZIMUTHS))

    def reference_latent(self, x):
        """Stage 1 as the convolutions it is written as."""
        return self.stage1(x).squeeze(3)

    def reference_forward(self, x):
        """The whole network as convolutions."""
        z = self.reference_latent(x).transpose(1, 2)
        z = torch.cat([z[:, :, -self.pad:], z, z[:, :, :self.pad]], dim=2)
        hidden, out = self.stage2
        return torch.sigmoid(_fp32_output(out, hidden(z)).squeeze(1))


ARCHITECTURES = {cls.architecture: cls for cls in (MlpGcc, CnnGccfb, TsnnGccfb)}
SHORT_NAMES = {"mlp": "mlp-gcc", "cnn": "cnn-gccfb", "tsnn": "tsnn-gccfb"}


def make(name):
    name = SHORT_NAMES.get(name, name)
    if name not in ARCHITECTURES:
        raise ValueError(f"unknown architecture '{name}': expected one of "
                         f"{', '.join(list(SHORT_NAMES) + list(ARCHITECTURES))}")
    return ARCHITECTURES[name]()
