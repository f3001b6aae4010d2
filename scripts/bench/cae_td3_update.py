#!/usr/bin/python3
"""Reference CAE-TD3 update in Python (Debian python3-torch), for `caerl bench update`.

The CAE-TD3 update (the CAE-TD3 paper, Sec. III.B and IV.A-C, eqs. (1)-(4)) with
caerl's architecture, sizes and update (src/nets/cae.{h,cpp}, src/algos/td3_core.cpp, the
cae_td3 defaults of src/config/schema.h and its preset in src/algos/cae_td3.cpp; docs/algorithms/cae_td3.md), written
with stock PyTorch modules the way a Python researcher would write it. Written for this
benchmark; no code copied (the paper has no reference code).
- encoder CAE(X), X [B, T = N + 1, D]: the T x D grid as a 1-channel image; nn.Conv2d 1 -> C,
  kernel 3 x 1 (depthwise along time), nn.Conv2d C -> C, kernel 1 x 3, groups = C (depthwise
  along the features), nn.Conv2d C -> C, kernel 1 x 1 (pointwise), ReLU ("same" zero padding);
  T*D grid tokens + a learned positional embedding; nn.MultiheadAttention(C, 4 heads,
  batch_first=True) with the padded steps masked out as keys, residual + nn.LayerNorm; mean over
  the valid tokens; nn.Linear(C, F) + nn.LayerNorm(F). C = 32, F = 64;
- actor a_t = tanh(MLP(LayerNorm([CAE_obs(s̄_t), o_t]))); each of the two critics
  Q = MLP(LayerNorm([CAE_obs(s̄_t), CAE_act(ā_t), a_t])) (--no-action-history, CAE-TD3-FO:
  LayerNorm([CAE_obs(s̄_t), a_t])), every encoder its own; MLPs 256-256 ReLU;
- update: TD3 with target y = r + 0.99 (1 - d) min_i Q'_i(s̄_{t+1}, [a_{t-N+1..t},
  clamp(pi'(s̄_{t+1}) + clip(0.2 eps, 0.5))]), critic loss MSE(Q1, y) + MSE(Q2, y), every second
  update the actor loss -Q1(s̄_t, [a_{t-N..t-1}, pi(s̄_t)]) and Polyak 0.005 over parameters and
  buffers; Adam 3e-4 for the actor and for both critics; targets by copy.deepcopy;
- sampling: a flat numpy buffer of 20,000 steps in episodes of 10..60 steps, indices uniform over
  the steps with N earlier steps in their episode (caerl's random_prefix: windows never padded,
  masks all ones but still applied), windows o_{t-N..t}, o_{t-N+1..t+1}, a_{t-N..t} gathered with
  numpy fancy indexing.
Prints one line: `python cae_td3: <X> updates/s (median of R rounds of K updates)`; the time of
one update includes sampling its batch, as in `caerl bench update`. --print-params prints the
parameter counts (actor + both critics, and the paper's Table 3 rule: actor + one critic).
"""
import copy

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

from bench_common import bench_parser, report_rate, seeded

# caerl's cae_td3 defaults (src/config/schema.h: algo.cae.*, algo.hidden, TD3 hyperparameters)
CHANNELS, KERNEL_TIME, KERNEL_FEATURE, HEADS, FEATURE = 32, 3, 3, 4, 64
HIDDEN = (256, 256)
GAMMA, TAU, LR, POLICY_NOISE, NOISE_CLIP, POLICY_DELAY = 0.99, 0.005, 3e-4, 0.2, 0.5, 2


def mlp(in_dim, hidden, out_dim):
    layers, d = [], in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    layers.append(nn.Linear(d, out_dim))
    return nn.Sequential(*layers)


class CaeEncoder(nn.Module):
    """x [B, T, D], mask [B, T] (1 = real step) -> feature [B, F]."""

    def __init__(self, steps, features):
        super().__init__()
        c = CHANNELS
        self.time_conv = nn.Conv2d(1, c, (KERNEL_TIME, 1), padding="same")
        self.feature_conv = nn.Conv2d(c, c, (1, KERNEL_FEATURE), padding="same", groups=c)
        self.pointwise = nn.Conv2d(c, c, 1)
        self.positional = nn.Parameter(torch.randn(steps * features, c) * 0.02)
        self.attention = nn.MultiheadAttention(c, HEADS, batch_first=True)
        self.attention_norm = nn.LayerNorm(c)
        self.project = nn.Linear(c, FEATURE)
        self.out_norm = nn.LayerNorm(FEATURE)

    def forward(self, x, mask):
        b, t, d = x.shape
        z = F.relu(self.pointwise(self.feature_conv(self.time_conv(x.unsqueeze(1)))))  # [B, C, T, D]
        tokens = z.flatten(2).transpose(1, 2) + self.positional  # [B, T*D, C], token t*D + d
        valid = mask.unsqueeze(2).expand(b, t, d).reshape(b, t * d)  # [B, T*D]
        att, _ = self.attention(tokens, tokens, tokens, key_padding_mask=valid == 0, need_weights=False)
        tokens = self.attention_norm(tokens + att)
        w = valid.unsqueeze(2)
        pooled = (tokens * w).sum(1) / w.sum(1).clamp(min=1.0)  # mean over the valid tokens
        return self.out_norm(self.project(pooled))


class Actor(nn.Module):
    def __init__(self, obs_dim, act_dim, history):
        super().__init__()
        self.encoder = CaeEncoder(history + 1, obs_dim)
        self.norm = nn.LayerNorm(FEATURE + obs_dim)
        self.mlp = mlp(FEATURE + obs_dim, HIDDEN, act_dim)

    def forward(self, obs, mask):  # obs [B, W, D] -> a_t [B, A]
        h = torch.cat([self.encoder(obs, mask), obs[:, -1]], 1)
        return torch.tanh(self.mlp(self.norm(h)))


class Critic(nn.Module):
    def __init__(self, obs_dim, act_dim, history, action_history):
        super().__init__()
        self.obs_encoder = CaeEncoder(history + 1, obs_dim)
        self.act_encoder = CaeEncoder(history + 1, act_dim) if action_history else None
        in_dim = FEATURE + (FEATURE if action_history else 0) + act_dim
        self.norm = nn.LayerNorm(in_dim)
        self.mlp = mlp(in_dim, HIDDEN, 1)

    def forward(self, obs, act, mask):  # obs [B, W, D], act [B, W, A] -> [B, 1]
        parts = [self.obs_encoder(obs, mask)]
        if self.act_encoder is not None:
            parts.append(self.act_encoder(act, mask))
        parts.append(act[:, -1])
        return self.mlp(self.norm(torch.cat(parts, 1)))


class TwinCritic(nn.Module):
    def __init__(self, *args):
        super().__init__()
        self.q1 = Critic(*args)
        self.q2 = Critic(*args)

    def forward(self, obs, act, mask):
        return self.q1(obs, act, mask), self.q2(obs, act, mask)


class Buffer:
    """flat numpy arrays of (o, a, r, o2, d) in episodes; windows of N + 1 steps at sample time."""

    def __init__(self, obs_dim, act_dim, size, history, rng):
        self.o = rng.standard_normal((size, obs_dim)).astype(np.float32)
        self.o2 = rng.standard_normal((size, obs_dim)).astype(np.float32)
        self.a = rng.uniform(-1, 1, (size, act_dim)).astype(np.float32)
        self.r = rng.standard_normal((size, 1)).astype(np.float32)
        self.d = np.zeros((size, 1), dtype=np.float32)
        # episodes of 10..60 steps; a step is sampled when it has N earlier steps in its episode
        valid, t = [], 0
        while t < size:
            n = min(int(rng.integers(10, 61)), size - t)
            self.d[t + n - 1] = 1.0
            valid.extend(range(t + history, t + n))
            t += n
        self.valid = np.asarray(valid, dtype=np.int64)
        self.offsets = np.arange(-history, 1)

    def sample(self, batch, rng):
        idx = self.valid[rng.integers(0, len(self.valid), size=batch)]
        win = idx[:, None] + self.offsets  # [B, W]: t-N .. t
        data = dict(obs=self.o[win], act=self.a[win], next_obs=self.o2[win], reward=self.r[idx],
                    done=self.d[idx], mask=np.ones(win.shape, dtype=np.float32))
        data["next_mask"] = data["mask"]
        return {k: torch.as_tensor(v) for k, v in data.items()}


def count(m):
    return sum(p.numel() for p in m.parameters())


def main():
    p = bench_parser(batch=256)
    p.add_argument("--history", type=int, default=3, help="N: windows of N + 1 steps")
    p.add_argument("--no-action-history", action="store_true", help="CAE-TD3-FO: no action encoder")
    p.add_argument("--print-params", action="store_true",
                   help="print the parameter counts (actor+critics, paper rule) and exit")
    a = p.parse_args()
    rng = seeded(a)

    N = a.history
    actor = Actor(a.obs_dim, a.act_dim, N)
    critic = TwinCritic(a.obs_dim, a.act_dim, N, not a.no_action_history)
    if a.print_params:
        print(f"python cae_td3 params: actor+critics {count(actor) + count(critic)}, "
              f"paper rule {count(actor) + count(critic.q1)} "
              f"(actor {count(actor)}, critic {count(critic.q1)})")
        return
    actor_target = copy.deepcopy(actor)
    critic_target = copy.deepcopy(critic)
    for q in list(actor_target.parameters()) + list(critic_target.parameters()):
        q.requires_grad = False
    actor_opt = torch.optim.Adam(actor.parameters(), lr=LR)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=LR)
    buf = Buffer(a.obs_dim, a.act_dim, a.buffer, N, rng)
    it = 0

    def polyak(target, online):
        with torch.no_grad():
            for t_, o_ in zip(list(target.parameters()) + list(target.buffers()),
                              list(online.parameters()) + list(online.buffers())):
                t_.mul_(1 - TAU).add_(o_, alpha=TAU)

    def update():
        nonlocal it
        it += 1
        b = buf.sample(a.batch, rng)
        obs, act, mask = b["obs"], b["act"], b["mask"]
        with torch.no_grad():  # eq. (3)
            noise = (torch.randn(a.batch, a.act_dim) * POLICY_NOISE).clamp(-NOISE_CLIP, NOISE_CLIP)
            a2 = (actor_target(b["next_obs"], b["next_mask"]) + noise).clamp(-1.0, 1.0)
            next_act = torch.cat([act[:, 1:], a2.unsqueeze(1)], 1)  # [a_{t-N+1..t}, a2]
            tq1, tq2 = critic_target(b["next_obs"], next_act, b["next_mask"])
            y = b["reward"] + GAMMA * (1 - b["done"]) * torch.min(tq1, tq2)
        q1, q2 = critic(obs, act, mask)
        critic_loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
        critic_opt.zero_grad()
        critic_loss.backward()
        critic_opt.step()
        if it % POLICY_DELAY == 0:  # eq. (4)
            act_pi = torch.cat([act[:, :-1], actor(obs, mask).unsqueeze(1)], 1)
            actor_loss = -critic.q1(obs, act_pi, mask).mean()
            actor_opt.zero_grad()
            actor_loss.backward()
            actor_opt.step()
            polyak(actor_target, actor)
            polyak(critic_target, critic)

    report_rate("cae_td3", update, a.updates, a.rounds, warmup=20, digits=1)


if __name__ == "__main__":
    main()
