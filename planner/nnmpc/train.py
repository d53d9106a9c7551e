"""Training of the NNMPC predictor with PyTorch (optional extra: ``pip install -e .[nnmpc]``).

Masked mean squared error of the displacement (m) over the horizon, Adam, minibatches
drawn from one seeded generator, single-threaded and deterministic: the same data,
seed and settings give the same weights. The result is a :class:`GruWeights` (numpy),
so planning never needs torch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.grid import GridConfig
from planner.nnmpc.features import N_FEATURES, constant_velocity, encode
from planner.nnmpc.gru import GruWeights


@dataclass(frozen=True)
class TrainConfig:
    """Hidden size, epochs, minibatch size, learning rate, L2 weight decay, seed."""

    hidden: int = 32
    epochs: int = 80
    batch: int = 128
    lr: float = 3e-3
    weight_decay: float = 1e-5
    seed: int = 0

    def __post_init__(self) -> None:
        if self.hidden < 1 or self.epochs < 1 or self.batch < 1 or self.lr <= 0:
            raise ValueError("TrainConfig: hidden, epochs, batch >= 1 and lr > 0")


def train(
    history: np.ndarray,
    plan: np.ndarray,
    future: np.ndarray,
    mask: np.ndarray,
    grid: GridConfig,
    cfg: TrainConfig = TrainConfig(),
) -> tuple[GruWeights, list[float]]:
    """Fit the GRU on windows (see :class:`qlk_cosim.nnmpc.data.Samples`); returns the
    weights and the mean training loss (m²) of each epoch. Raises ImportError if torch
    is missing."""
    import torch

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    x = torch.tensor(encode(history, plan, grid), dtype=torch.float32)
    target = torch.tensor(future - constant_velocity(history, grid), dtype=torch.float32)
    m = torch.tensor(mask, dtype=torch.float32)
    gru = torch.nn.GRU(N_FEATURES, cfg.hidden, batch_first=True)
    head = torch.nn.Linear(cfg.hidden, 1)
    params = [*gru.parameters(), *head.parameters()]
    opt = torch.optim.Adam(params, lr=cfg.lr, weight_decay=cfg.weight_decay)
    rng = np.random.default_rng(cfg.seed)
    horizon = target.shape[1]
    losses = []
    for _ in range(cfg.epochs):
        order = rng.permutation(len(x))
        total = 0.0
        for i in range(0, len(order), cfg.batch):
            idx = torch.as_tensor(order[i : i + cfg.batch])
            out, _h = gru(x[idx])
            pred = head(out[:, -horizon:]).squeeze(-1)
            mb = m[idx]
            loss = ((pred - target[idx]) ** 2 * mb).sum() / mb.sum().clamp(min=1.0)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(x))
    sd = {k: v.detach().double().numpy() for k, v in gru.state_dict().items()}
    weights = GruWeights(
        w_ih=sd["weight_ih_l0"],
        w_hh=sd["weight_hh_l0"],
        b_ih=sd["bias_ih_l0"],
        b_hh=sd["bias_hh_l0"],
        w_out=head.weight.detach().double().numpy()[0],
        b_out=head.bias.detach().double().numpy()[0].reshape(()),
    )
    return weights, losses
