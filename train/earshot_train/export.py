"""Export of a trained network to an earshot model file: batch norm folded into the layer
before it (eval-mode statistics), tensors named as core/networks expects them."""

import numpy as np
import torch

from . import model_file, networks


def _fold(block):
    """(weight, bias) of Sequential(layer, batch norm, ReLU) with the norm folded in."""
    layer, norm = block[0], block[1]
    scale = norm.weight.detach() / torch.sqrt(norm.running_var + norm.eps)
    weight = layer.weight.detach() * scale.reshape((-1,) + (1,) * (layer.weight.dim() - 1))
    bias = (layer.bias.detach() - norm.running_mean) * scale + norm.bias.detach()
    return weight.numpy(), bias.numpy()


def _plain(layer):
    return layer.weight.detach().numpy(), layer.bias.detach().numpy()


def tensors_of(model):
    layers = []
    if isinstance(model, networks.MlpGcc):
        layers = [(f"fc{i + 1}", _fold(b)) for i, b in enumerate(model.hidden)]
        layers.append(("out", _plain(model.out)))
    elif isinstance(model, networks.CnnGccfb):
        layers = [(f"conv{i + 1}", _fold(b)) for i, b in enumerate(model.conv)]
        layers.append(("out", _plain(model.out)))
    elif isinstance(model, networks.TsnnGccfb):
        conv, fc1, fc2 = (_fold(b) for b in model.stage1)
        squeeze = lambda wb: (wb[0].reshape(wb[0].shape[0], -1), wb[1])  # 1x1 conv: a matrix
        layers = [("stage1.conv", conv), ("stage1.fc1", squeeze(fc1)),
                  ("stage1.fc2", squeeze(fc2)), ("stage2.conv", _fold(model.stage2[0])),
                  ("stage2.out", squeeze(_plain(model.stage2[1])))]
    else:
        raise TypeError(f"no export for {type(model).__name__}")
    tensors = []
    for name, (weight, bias) in layers:
        tensors += [(f"{name}.weight", weight), (f"{name}.bias", bias)]
    return tensors


def array_positions(geometry_toml):
    return model_file.read_positions(geometry_toml)


def export(model, path, array_name, positions, training):
    model.eval()
    metadata = model_file.metadata_toml(model.architecture, model.feature_kind, array_name,
                                        positions, training)
    model_file.write(path, metadata, tensors_of(model))


def write_golden(model, features, prefix, count=16):
    """Evenly spaced frames of `features` and the PyTorch eval-mode outputs for them."""
    model.eval()
    index = np.linspace(0, len(features) - 1, min(count, len(features))).astype(int)
    x = np.ascontiguousarray(features[index], dtype=np.float32)
    with torch.no_grad():
        y = model(torch.from_numpy(x)).numpy().astype(np.float32)
    np.save(f"{prefix}-input.npy", x)
    np.save(f"{prefix}-output.npy", y)
