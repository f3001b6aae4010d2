#!/usr/bin/python3
"""Reference LSTM-TD3 update in Python (Debian python3-torch), for `caerl bench update`.

The update of the reference implementation (LinghengMeng/LSTM-TD3 at 7741762, lstm_td3_main.py,
as docs/algorithms/lstm_td3.md describes it), written for this benchmark; no code
copied:
- networks: each of pi, Q1, Q2 has its own memory branch (Linear+ReLU 128 -> nn.LSTM 128 ->
  the output at index len-1 picked with a gather, a zero length read as length 1), a current
  feature branch (Linear+ReLU 128, 128 on o_t, or on (o_t, a_t) for Q), and post-combination
  layers (Linear+ReLU 128 -> output; pi: tanh). The actor's history holds (o, a) pairs, the
  critics' observations only (the command-line flag for the critics is never passed on);
- sampling: a flat FIFO of transitions, indices uniform in [L, size), histories of up to L
  earlier steps cut after the last stored done, right-padded with zeros, built in a Python loop
  per sample; the next-step history is the same slice shifted by one;
- update: Adam 1e-3 for pi and for both Qs (one optimiser), target smoothing 0.2 / 0.5, policy
  delay 2 (Q parameters frozen during the policy step), Polyak 0.995 over the parameters.
Prints one line: `python lstm_td3: <X> updates/s (median of R rounds of K updates)`; the time of
one update includes sampling its batch, as in `caerl bench update`.
"""
import copy
import itertools

import numpy as np
import torch
import torch.nn as nn

from bench_common import bench_parser, report_rate, seeded


def relu_layers(sizes_in, sizes):
    layers, d = [], sizes_in
    for h in sizes:
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    return nn.Sequential(*layers), d


class Memory(nn.Module):
    """history [B, L, in] right-padded, lengths [B] -> the output at the last valid step."""

    def __init__(self, in_dim, pre, lstm, after):
        super().__init__()
        self.pre, d = relu_layers(in_dim, pre)
        self.lstms = nn.ModuleList()
        for h in lstm:
            self.lstms.append(nn.LSTM(d, h, batch_first=True))
            d = h
        self.after, d = relu_layers(d, after)
        self.out_dim = d

    def forward(self, hist, lengths):
        x = self.pre(hist)
        for lstm in self.lstms:
            x, _ = lstm(x)
        x = self.after(x)
        last = (lengths.clamp(min=1) - 1).long().view(-1, 1, 1).expand(-1, 1, x.size(-1))
        return torch.gather(x, 1, last).squeeze(1)


class Actor(nn.Module):
    def __init__(self, obs_dim, act_dim, sizes, past_act):
        super().__init__()
        self.past_act = past_act
        self.mem = Memory(obs_dim + (act_dim if past_act else 0), *sizes["memory"])
        self.cur, d = relu_layers(obs_dim, sizes["current"])
        self.post, d2 = relu_layers(self.mem.out_dim + d, sizes["post"])
        self.out = nn.Linear(d2, act_dim)

    def forward(self, o, h_o, h_a, h_len):
        h = torch.cat([h_o, h_a], -1) if self.past_act else h_o
        x = torch.cat([self.mem(h, h_len), self.cur(o)], -1)
        return torch.tanh(self.out(self.post(x)))


class Critic(nn.Module):
    def __init__(self, obs_dim, act_dim, sizes, past_act):
        super().__init__()
        self.past_act = past_act
        self.mem = Memory(obs_dim + (act_dim if past_act else 0), *sizes["memory"])
        self.cur, d = relu_layers(obs_dim + act_dim, sizes["current"])
        self.post, d2 = relu_layers(self.mem.out_dim + d, sizes["post"])
        self.out = nn.Linear(d2, 1)

    def forward(self, o, a, h_o, h_a, h_len):
        h = torch.cat([h_o, h_a], -1) if self.past_act else h_o
        x = torch.cat([self.mem(h, h_len), self.cur(torch.cat([o, a], -1))], -1)
        return self.out(self.post(x)).squeeze(-1)


class ActorCritic(nn.Module):
    def __init__(self, obs_dim, act_dim, sizes):
        super().__init__()
        self.pi = Actor(obs_dim, act_dim, sizes, past_act=True)
        self.q1 = Critic(obs_dim, act_dim, sizes, past_act=False)
        self.q2 = Critic(obs_dim, act_dim, sizes, past_act=False)


class Buffer:
    """flat FIFO of (o, a, r, o2, d); histories are built at sample time, right-padded."""

    def __init__(self, obs_dim, act_dim, size, rng):
        self.o = rng.standard_normal((size, obs_dim)).astype(np.float32)
        self.o2 = rng.standard_normal((size, obs_dim)).astype(np.float32)
        self.a = rng.uniform(-1, 1, (size, act_dim)).astype(np.float32)
        self.r = rng.standard_normal(size).astype(np.float32)
        # episodes of 10..60 steps, every end stored as done (the sampler cuts histories there)
        self.d = np.zeros(size, dtype=np.float32)
        t = 0
        while t < size:
            t += int(rng.integers(10, 61))
            if t <= size:
                self.d[t - 1] = 1.0
        self.size, self.obs_dim, self.act_dim = size, obs_dim, act_dim

    def sample(self, batch, hist_len, rng):
        idx = rng.integers(hist_len, self.size, size=batch)
        h_o = np.zeros((batch, hist_len, self.obs_dim), dtype=np.float32)
        h_a = np.zeros((batch, hist_len, self.act_dim), dtype=np.float32)
        h_o2 = np.zeros_like(h_o)
        h_a2 = np.zeros_like(h_a)
        h_len = np.zeros(batch, dtype=np.float32)
        h_len2 = np.zeros(batch, dtype=np.float32)
        for k, i in enumerate(idx):
            start = max(i - hist_len, 0)
            ends = np.where(self.d[start:i] == 1)[0]
            if len(ends) != 0:
                start += ends[-1] + 1
            n = i - start
            h_len[k] = n
            h_len2[k] = 1 if n == 0 else n
            h_o[k, :n] = self.o[start:i]
            h_a[k, :n] = self.a[start:i]
            h_o2[k, :n] = self.o2[start:i]
            h_a2[k, :n] = self.a[start + 1:i + 1]
        data = dict(o=self.o[idx], a=self.a[idx], r=self.r[idx], o2=self.o2[idx], d=self.d[idx],
                    h_o=h_o, h_a=h_a, h_len=h_len, h_o2=h_o2, h_a2=h_a2, h_len2=h_len2)
        return {k: torch.as_tensor(v, dtype=torch.float32) for k, v in data.items()}


def main():
    p = bench_parser(batch=100)
    p.add_argument("--history", type=int, default=5)
    a = p.parse_args()
    rng = seeded(a)

    # the reference's command-line sizes: pre [128], LSTM [128], after [], current [128, 128],
    # post [128]
    sizes = {"memory": ([128], [128], []), "current": [128, 128], "post": [128]}
    ac = ActorCritic(a.obs_dim, a.act_dim, sizes)
    ac_targ = copy.deepcopy(ac)
    for q in ac_targ.parameters():
        q.requires_grad = False
    q_params = list(itertools.chain(ac.q1.parameters(), ac.q2.parameters()))
    pi_opt = torch.optim.Adam(ac.pi.parameters(), lr=1e-3)
    q_opt = torch.optim.Adam(q_params, lr=1e-3)
    buf = Buffer(a.obs_dim, a.act_dim, a.buffer, rng)
    gamma, polyak, target_noise, noise_clip, policy_delay = 0.99, 0.995, 0.2, 0.5, 2
    it = 0

    def update():
        nonlocal it
        it += 1
        b = buf.sample(a.batch, a.history, rng)
        # critic loss
        q1 = ac.q1(b["o"], b["a"], b["h_o"], b["h_a"], b["h_len"])
        q2 = ac.q2(b["o"], b["a"], b["h_o"], b["h_a"], b["h_len"])
        with torch.no_grad():
            pi_t = ac_targ.pi(b["o2"], b["h_o2"], b["h_a2"], b["h_len2"])
            eps = (torch.randn_like(pi_t) * target_noise).clamp(-noise_clip, noise_clip)
            a2 = (pi_t + eps).clamp(-1.0, 1.0)
            q1_t = ac_targ.q1(b["o2"], a2, b["h_o2"], b["h_a2"], b["h_len2"])
            q2_t = ac_targ.q2(b["o2"], a2, b["h_o2"], b["h_a2"], b["h_len2"])
            backup = b["r"] + gamma * (1 - b["d"]) * torch.min(q1_t, q2_t)
        loss_q = ((q1 - backup) ** 2).mean() + ((q2 - backup) ** 2).mean()
        q_opt.zero_grad()
        loss_q.backward()
        q_opt.step()
        if it % policy_delay == 0:
            for q in q_params:
                q.requires_grad = False
            pi_opt.zero_grad()
            loss_pi = -ac.q1(b["o"], ac.pi(b["o"], b["h_o"], b["h_a"], b["h_len"]),
                             b["h_o"], b["h_a"], b["h_len"]).mean()
            loss_pi.backward()
            pi_opt.step()
            for q in q_params:
                q.requires_grad = True
            with torch.no_grad():
                for p_, p_t in zip(ac.parameters(), ac_targ.parameters()):
                    p_t.mul_(polyak)
                    p_t.add_((1 - polyak) * p_)

    report_rate("lstm_td3", update, a.updates, a.rounds, warmup=20, digits=1)


if __name__ == "__main__":
    main()
