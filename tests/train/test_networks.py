"""train/'s fast forms against the networks as the paper writes them: TSNN-GCCFB's matrix
products over unfolded windows compute the same function as its convolutions (outputs,
gradients and batch-norm statistics, on random weights and statistics); bf16 mixed
precision keeps the weights fp32 and tracks the fp32 loss."""

import copy
import pathlib
import sys
import unittest

import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "train"))
from earshot_train import networks, training  # noqa: E402


def randomized_tsnn(seed):
    torch.manual_seed(seed)
    model = networks.make("tsnn")
    for module in model.modules():  # batch norms far from the identity they start as
        if isinstance(module, torch.nn.modules.batchnorm._BatchNorm):
            module.running_mean.uniform_(-0.5, 0.5)
            module.running_var.uniform_(0.5, 2.0)
            module.weight.data.uniform_(0.5, 1.5)
            module.bias.data.uniform_(-0.2, 0.2)
    return model


class MatrixFormOfTsnn(unittest.TestCase):
    def setUp(self):
        self.model = randomized_tsnn(3)
        torch.manual_seed(4)
        self.x = torch.rand(6, networks.PAIRS, networks.BANDS, networks.DELAYS) * 0.8 - 0.2

    def test_eval_outputs_and_latent_agree(self):
        self.model.eval()
        with torch.no_grad():
            fast, reference = self.model.matrix_forward(self.x), self.model.reference_forward(self.x)
            self.assertEqual(fast.shape, (6, networks.AZIMUTHS))
            self.assertLess((fast - reference).abs().max().item(), 1e-5)
            latent = self.model.matrix_latent(self.x)
            self.assertEqual(latent.shape, (6, networks.AZIMUTHS, 36))
            self.assertLess((latent - self.model.reference_latent(self.x)).abs().max().item(),
                            1e-4 * latent.abs().max().item())

    def test_training_mode_gradients_and_running_statistics_agree(self):
        fast, reference = self.model, copy.deepcopy(self.model)
        fast.train()
        reference.train()
        y = torch.rand(6, networks.AZIMUTHS)
        torch.mean((fast.matrix_forward(self.x) - y) ** 2).backward()
        torch.mean((reference.reference_forward(self.x) - y) ** 2).backward()
        for (name, a), b in zip(fast.named_parameters(), reference.parameters()):
            # (A bias just before a batch norm has no gradient: both are rounding noise.)
            scale = b.grad.abs().max().item()
            self.assertLess((a.grad - b.grad).abs().max().item(), 1e-3 * scale + 1e-7, name)
        weight = fast.stage2[0][0].weight.grad
        self.assertGreater(weight.abs().max().item(), 1e-4)
        for (name, a), b in zip(fast.named_buffers(), reference.buffers()):
            self.assertLess((a.float() - b.float()).abs().max().item(), 1e-5, name)


class MixedPrecision(unittest.TestCase):
    def test_bf16_steps_keep_fp32_weights_and_follow_the_fp32_loss(self):
        torch.manual_seed(5)
        x = torch.rand(32, networks.PAIRS, networks.BANDS, networks.DELAYS) * 0.8 - 0.2
        y = torch.rand(32, networks.AZIMUTHS)
        losses = {}
        for precision in ("fp32", "bf16"):
            model = randomized_tsnn(6)
            model.train()
            optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
            # The matrix form in both, so that only the precision differs.
            losses[precision] = [training.step(model, optimizer, x, y, False, precision,
                                               "matrix") for _ in range(5)]
            self.assertTrue(all(p.dtype == torch.float32 for p in model.parameters()))
            with training.autocast(precision):
                self.assertEqual(model(x).dtype, torch.float32)  # the output layer in fp32
        self.assertLess(losses["fp32"][-1], losses["fp32"][0])
        self.assertLess(losses["bf16"][-1], losses["bf16"][0])
        # bf16 keeps 8 bits of mantissa (0.4 % per rounding); five Adam steps of a deep
        # network compound it, and CPUs without AVX512_BF16 round at other points of each
        # product (2.7 % apart measured on one): 5 %, still far below a loss gone wrong.
        for a, b in zip(losses["fp32"], losses["bf16"]):
            self.assertAlmostEqual(a, b, delta=0.05 * a)

    def test_precision_names(self):
        self.assertIn(training.resolve_precision("auto"), ("bf16", "fp32"))
        self.assertEqual(training.resolve_precision("fp32"), "fp32")
        with self.assertRaises(ValueError):
            training.resolve_precision("fp8")


if __name__ == "__main__":
    unittest.main()
