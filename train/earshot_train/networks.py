"""The paper's three networks (He, Motlicek, Odobez, ICRA 2018) in PyTorch.

Every hidden layer is linear (or convolution) -> batch norm -> ReLU, so that export can fold
the batch norm into the layer before it. Layer names are the tensor names of the model file
(docs/MODEL_FORMAT.md); the C++ forward pass (core/networks) follows the same order.
"""

import torch
from torch import nn

PAIRS, BANDS, DELAYS, AZIMUTHS = 6, 40, 51, 360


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
        return torch.sigmoid(self.out(self.hidden(x.reshape(x.shape[0], -1))))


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
        return torch.sigmoid(self.out(self.conv(x).reshape(x.shape[0], -1)))


class TsnnGccfb(nn.Module):
    """Two-stage network. Stage 1: one subnet on every window of 5 neighbouring bands x all
    pairs and delays (a 5x51 convolution), two 1x1 layers, giving a latent 360-bin DOA
    likelihood per band position (36). Stage 2: one subnet per azimuth over 11 neighbouring
    azimuths (circular padding of 5 each side) x all band positions, one hidden layer,
    one sigmoid output."""
    architecture = "tsnn-gccfb"
    feature_kind = "gccfb"

    def __init__(self, hidden=500, band_window=5, azimuth_window=11):
        super().__init__()
        self.positions = BANDS - band_window + 1
        self.pad = azimuth_window // 2
        self.stage1 = nn.Sequential(
            _block(nn.Conv2d(PAIRS, hidden, (band_window, DELAYS)), hidden, 2),
            _block(nn.Conv2d(hidden, hidden, 1), hidden, 2),
            _block(nn.Conv2d(hidden, AZIMUTHS, 1), AZIMUTHS, 2))
        self.stage2 = nn.Sequential(
            _block(nn.Conv1d(self.positions, hidden, azimuth_window), hidden, 1),
            nn.Conv1d(hidden, 1, 1))

    def latent(self, x):
        """[batch][360 azimuths][36 band positions]."""
        return self.stage1(x).squeeze(3)

    def forward(self, x):
        z = self.latent(x).transpose(1, 2)  # [batch][positions][azimuths]
        z = torch.cat([z[:, :, -self.pad:], z, z[:, :, :self.pad]], dim=2)
        return torch.sigmoid(self.stage2(z).squeeze(1))


ARCHITECTURES = {cls.architecture: cls for cls in (MlpGcc, CnnGccfb, TsnnGccfb)}
SHORT_NAMES = {"mlp": "mlp-gcc", "cnn": "cnn-gccfb", "tsnn": "tsnn-gccfb"}


def make(name):
    name = SHORT_NAMES.get(name, name)
    if name not in ARCHITECTURES:
        raise ValueError(f"unknown architecture '{name}': expected one of "
                         f"{', '.join(list(SHORT_NAMES) + list(ARCHITECTURES))}")
    return ARCHITECTURES[name]()
