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


def _layers(model):
    """(tensor name prefix, module) of every exported layer, in the file's order: a
    module is Sequential(layer, batch norm, ReLU), whose norm export folds in, or a plain
    layer."""
    if isinstance(model, networks.MlpGcc):
        return [(f"fc{i + 1}", b) for i, b in enumerate(model.hidden)] + [("out", model.out)]
    if isinstance(model, networks.CnnGccfb):
        return [(f"conv{i + 1}", b) for i, b in enumerate(model.conv)] + [("out", model.out)]
    if isinstance(model, networks.TsnnGccfb):
        names = ("stage1.conv", "stage1.fc1", "stage1.fc2")
        return list(zip(names, model.stage1)) + [("stage2.conv", model.stage2[0]),
                                                  ("stage2.out", model.stage2[1])]
    raise TypeError(f"no export for {type(model).__name__}")


def _folded(module):
    return isinstance(module, torch.nn.Sequential)


def _weighted(module):
    """The layer whose weight and bias the file holds (of a folded block, its first)."""
    return module[0] if _folded(module) else module


def tensors_of(model):
    tensors = []
    for name, module in _layers(model):
        weight, bias = _fold(module) if _folded(module) else _plain(module)
        # A 1x1 convolution is a matrix in the file (core/networks).
        if name in ("stage1.fc1", "stage1.fc2", "stage2.out"):
            weight = weight.reshape(weight.shape[0], -1)
        tensors += [(f"{name}.weight", weight), (f"{name}.bias", bias)]
    return tensors


def checked_tensors(model, path):
    """{name: float32 array} of model file `path` after checking that it holds `model`'s
    network: its architecture, and every tensor of it there in its shape. ValueError
    naming the file and the tensor otherwise."""
    architecture = model_file.read_metadata(path).get("architecture")
    if architecture != model.architecture:
        raise ValueError(f"{path}: a model of architecture '{architecture}', expected "
                         f"'{model.architecture}'")
    tensors = model_file.read_float_tensors(path)
    for name, module in _layers(model):
        layer = _weighted(module)
        for part in ("weight", "bias"):
            key, target = f"{name}.{part}", getattr(layer, part)
            if key not in tensors:
                raise ValueError(f"{path}: no tensor '{key}'")
            value = tensors[key]
            # The file holds a 1x1 convolution as a matrix: same values, fewer dimensions.
            if value.size != target.numel() or (value.ndim == target.dim() and
                                                value.shape != tuple(target.shape)):
                raise ValueError(f"{path}: tensor '{key}' has shape {list(value.shape)}, "
                                 f"expected {list(target.shape)}")
    return tensors


def load(model, path, calibration):
    """The weights of model file `path` (of model's architecture; float tensors, so a
    quantized file too) into `model`, to train on from there (load_tensors). ValueError as
    checked_tensors says."""
    load_tensors(model, checked_tensors(model, path), calibration)


def load_tensors(model, tensors, calibration):
    """`tensors` (checked_tensors of a file) into `model`. Export folded each batch norm
    into the layer before it, so the norms are rebuilt: statistics of the layer's output z
    on the frames `calibration` [N][...], running mean mu and variance var, weight
    sqrt(var + eps) and bias mu. In eval mode the network then computes exactly the file's
    function (norm(z) = z), and in training mode nearly (batch statistics near mu and
    var), so training continues from the file's network rather than from a perturbed
    one."""
    norms = []
    with torch.no_grad():
        for name, module in _layers(model):
            layer = _weighted(module)
            for part in ("weight", "bias"):
                target = getattr(layer, part)
                target.copy_(torch.from_numpy(tensors[f"{name}.{part}"]).reshape(target.shape))
            if _folded(module):
                norm = module[1]
                # The identity while the statistics are measured: norm(z) = z in eval mode.
                norm.running_mean.zero_()
                norm.running_var.fill_(1.0 - norm.eps)
                norm.weight.fill_(1.0)
                norm.bias.zero_()
                norms.append(norm)
        _calibrate(model, norms, calibration)


def _calibrate(model, norms, frames, batch=1024):
    """Each norm's input statistics on `frames`, the network in eval mode (the file's
    function), per channel over frames and positions; then the norm set as load() says."""
    sums = {id(n): [0.0, 0.0, 0] for n in norms}

    def record(norm, inputs):
        z = inputs[0].double().transpose(0, 1).reshape(norm.num_features, -1)
        entry = sums[id(norm)]
        entry[0] = entry[0] + z.sum(1)
        entry[1] = entry[1] + (z * z).sum(1)
        entry[2] += z.shape[1]

    hooks = [n.register_forward_pre_hook(record) for n in norms]
    was_training = model.training
    model.eval()
    try:
        for start in range(0, len(frames), batch):
            x = torch.from_numpy(np.ascontiguousarray(frames[start:start + batch],
                                                      dtype=np.float32))
            model(x)  # fp32: the reference form, which calls the norm modules
    finally:
        for hook in hooks:
            hook.remove()
        model.train(was_training)
    for norm in norms:
        total, squares, count = sums[id(norm)]
        if count == 0:
            raise RuntimeError(f"{type(model).__name__}: a batch norm was not reached in "
                               "the forward pass: its statistics cannot be measured")
        mean = total / count
        var = (squares / count - mean * mean).clamp(min=0.0)
        norm.running_mean.copy_(mean.float())
        norm.running_var.copy_(var.float())
        norm.weight.copy_(torch.sqrt(var + norm.eps).float())
        norm.bias.copy_(mean.float())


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
