"""Fine-tuning from a model file (train.py --init FILE.eshm, export.load): the file's float
tensors read back, quantized files included, and the network rebuilt from them computes the
file's function. Export folds each batch norm into the layer before it; load rebuilds the
norms from the statistics of calibration frames, so that in eval mode the network is the
exported one, and in training mode, on the calibration frames themselves, too (batch
statistics = the measured ones). Checked on random weights and norm statistics of all
three architectures, against the network that was exported."""

import pathlib
import struct
import sys
import tempfile
import unittest
import zlib

import numpy as np
import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "train"))
from earshot_train import export, model_file, networks  # noqa: E402

INPUT_SHAPES = {"mlp": (networks.PAIRS, networks.DELAYS),
                "cnn": (networks.PAIRS, networks.BANDS, networks.DELAYS),
                "tsnn": (networks.PAIRS, networks.BANDS, networks.DELAYS)}


def randomized(arch, seed):
    """A network with random weights and batch norms far from the identity they start as."""
    torch.manual_seed(seed)
    model = networks.make(arch)
    for module in model.modules():
        if isinstance(module, torch.nn.modules.batchnorm._BatchNorm):
            module.running_mean.uniform_(-0.5, 0.5)
            module.running_var.uniform_(0.5, 2.0)
            module.weight.data.uniform_(0.5, 1.5)
            module.bias.data.uniform_(-0.2, 0.2)
    return model.eval()


def frames(arch, count, seed):
    generator = torch.Generator().manual_seed(seed)
    return (torch.rand((count,) + INPUT_SHAPES[arch], generator=generator) * 0.8 - 0.2).numpy()


def add_int8_tensor(path, name, values):
    """Rewrites a version-1 file as version 2 with one more tensor of type 2 (int8), as
    `earshot quantize` adds them, with a fresh size and checksum."""
    data = bytearray(pathlib.Path(path).read_bytes()[:-4])
    header = len(model_file.MAGIC) + 4 + 4 + 8
    (length,) = struct.unpack_from("<I", data, header)
    count_at = header + 4 + length
    (count,) = struct.unpack_from("<I", data, count_at)
    struct.pack_into("<I", data, count_at, count + 1)
    encoded = name.encode()
    data += struct.pack("<I", len(encoded)) + encoded + struct.pack("<III", 2, 1, len(values))
    data += np.asarray(values, dtype=np.int8).tobytes()
    struct.pack_into("<IIQ", data, len(model_file.MAGIC), 2, 0, len(data) + 4)
    data += struct.pack("<I", zlib.crc32(bytes(data)) & 0xFFFFFFFF)
    pathlib.Path(path).write_bytes(bytes(data))


class InitFromModelFile(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = pathlib.Path(self.dir.name) / "m.eshm"

    def tearDown(self):
        self.dir.cleanup()

    def exported(self, arch, seed=1):
        model = randomized(arch, seed)
        export.export(model, self.path, "test", [[0.0, 0.0, 0.0]], {"epochs": 1})
        return model

    def test_every_architecture_computes_the_exported_function(self):
        for arch in ("mlp", "cnn", "tsnn"):
            with self.subTest(arch=arch):
                original = self.exported(arch)
                calibration = frames(arch, 96, seed=7)
                loaded = networks.make(arch)
                export.load(loaded, self.path, calibration)
                x = torch.from_numpy(frames(arch, 8, seed=8))
                with torch.no_grad():
                    want = original(x)
                    got = loaded.eval()(x)
                self.assertLess((got - want).abs().max().item(), 2e-5)
                # Exporting the rebuilt network gives the file's tensors back.
                again = dict(export.tensors_of(loaded))
                for name, value in export.tensors_of(original):
                    np.testing.assert_allclose(again[name], value, rtol=1e-4, atol=1e-5,
                                               err_msg=f"{arch}: {name}")
                # In training mode on the calibration frames, batch statistics are the
                # measured ones: the same function again.
                with torch.no_grad():
                    want = original(torch.from_numpy(calibration))
                    got = loaded.train()(torch.from_numpy(calibration))
                self.assertLess((got - want).abs().max().item(), 1e-4)

    def test_the_shipped_models_give_their_golden_outputs(self):
        """The shipped (quantized) files, loaded, against the outputs PyTorch gave for the
        golden frames when each was exported (tests/data/models: what the C++ forward pass
        is tested against too); the golden frames also serve as calibration."""
        root = pathlib.Path(__file__).resolve().parents[2]
        for arch, name in (("mlp", "mlp-gcc"), ("cnn", "cnn-gccfb"), ("tsnn", "tsnn-gccfb")):
            with self.subTest(arch=arch):
                x = np.load(root / "tests/data/models" / f"{name}-golden-input.npy")
                want = np.load(root / "tests/data/models" / f"{name}-golden-output.npy")
                model = networks.make(arch)
                export.load(model, root / "models" / f"{name}.eshm", x)
                with torch.no_grad():
                    got = model.eval()(torch.from_numpy(x)).numpy()
                self.assertLess(np.abs(got - want).max(), 1e-4)

    def test_a_quantized_file_is_read_by_its_float_tensors(self):
        original = self.exported("mlp")
        add_int8_tensor(self.path, "fc1.weight_int8", [1, -2, 3])
        tensors = model_file.read_float_tensors(self.path)
        self.assertNotIn("fc1.weight_int8", tensors)
        np.testing.assert_array_equal(tensors["out.bias"], original.out.bias.detach().numpy())
        loaded = networks.make("mlp")
        export.load(loaded, self.path, frames("mlp", 32, seed=2))
        x = torch.from_numpy(frames("mlp", 4, seed=3))
        with torch.no_grad():
            self.assertLess((loaded.eval()(x) - original(x)).abs().max().item(), 2e-5)

    def test_other_files_are_refused_by_name(self):
        self.exported("cnn")
        with self.assertRaisesRegex(ValueError, r"m\.eshm: a model of architecture "
                                                r"'cnn-gccfb', expected 'mlp-gcc'"):
            export.load(networks.make("mlp"), self.path, frames("mlp", 4, seed=1))
        model = randomized("mlp", 1)
        tensors = [t for t in export.tensors_of(model) if t[0] != "fc2.bias"]
        metadata = model_file.metadata_toml("mlp-gcc", "gcc", "test", [[0.0, 0.0, 0.0]], {})
        model_file.write(self.path, metadata, tensors)
        with self.assertRaisesRegex(ValueError, r"m\.eshm: no tensor 'fc2.bias'"):
            export.load(networks.make("mlp"), self.path, frames("mlp", 4, seed=1))
        tensors = [(n, v[:-1] if n == "out.weight" else v) for n, v in export.tensors_of(model)]
        model_file.write(self.path, metadata, tensors)
        with self.assertRaisesRegex(ValueError, r"m\.eshm: tensor 'out.weight' has shape "
                                                r"\[359, 1000\], expected \[360, 1000\]"):
            export.load(networks.make("mlp"), self.path, frames("mlp", 4, seed=1))
        data = bytearray(self.path.read_bytes())
        data[-10] ^= 0xFF
        self.path.write_bytes(bytes(data))
        with self.assertRaisesRegex(ValueError, r"m\.eshm: corrupt model file"):
            model_file.read_float_tensors(self.path)


if __name__ == "__main__":
    unittest.main()
