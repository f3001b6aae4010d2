#!/usr/bin/python3
"""The reference TD3 (sfujim/TD3: TD3.py and main.py, as ../shared/reference/BASELINES.md section 1
describes them) in Python, trained on caerl's own C++ environment through scripts/crosscheck/env_pipe.

It separates the two halves of a learning result: if this program learns where `caerl train` does
not, the C++ agent or trainer is at fault; if it does not either, the environment (or the target).
Written for caerl; no code copied. Prints one line per evaluation and writes a CSV.

  /usr/bin/python3 scripts/crosscheck/td3_on_caerl_env.py --pipe build/release/env_pipe --env Hopper-v4 \
      --seed 0 --steps 200000 --out /tmp/py_td3_hopper_s0.csv
"""
import argparse
import copy
import struct
import subprocess
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F


class PipeEnv:
    def __init__(self, pipe, env_id):
        self.p = subprocess.Popen([pipe, env_id], stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.obs_dim, self.act_dim, self.max_steps = struct.unpack("3i", self._read(12))

    def _read(self, n):
        b = self.p.stdout.read(n)
        if len(b) != n:
            sys.exit("env_pipe ended")
        return b

    def reset(self, seed):
        self.p.stdin.write(b"r" + struct.pack("Q", seed))
        self.p.stdin.flush()
        return np.frombuffer(self._read(8 * self.obs_dim), dtype=np.float64).copy()

    def step(self, a):
        self.p.stdin.write(b"s" + np.asarray(a, dtype=np.float64).tobytes())
        self.p.stdin.flush()
        o = np.frombuffer(self._read(8 * self.obs_dim), dtype=np.float64).copy()
        r, term, trunc = struct.unpack("dBB", self._read(10))
        return o, r, bool(term), bool(trunc)


class Actor(nn.Module):
    def __init__(self, s, a):
        super().__init__()
        self.l1, self.l2, self.l3 = nn.Linear(s, 256), nn.Linear(256, 256), nn.Linear(256, a)

    def forward(self, x):
        return torch.tanh(self.l3(F.relu(self.l2(F.relu(self.l1(x))))))


class Critic(nn.Module):
    def __init__(self, s, a):
        super().__init__()
        self.l1, self.l2, self.l3 = nn.Linear(s + a, 256), nn.Linear(256, 256), nn.Linear(256, 1)
        self.l4, self.l5, self.l6 = nn.Linear(s + a, 256), nn.Linear(256, 256), nn.Linear(256, 1)

    def forward(self, s, a):
        sa = torch.cat([s, a], 1)
        return (self.l3(F.relu(self.l2(F.relu(self.l1(sa))))),
                self.l6(F.relu(self.l5(F.relu(self.l4(sa))))))

    def q1(self, s, a):
        sa = torch.cat([s, a], 1)
        return self.l3(F.relu(self.l2(F.relu(self.l1(sa)))))


def evaluate(actor, env, seed, episodes=10):
    total = 0.0
    for ep in range(episodes):
        o = env.reset(seed + 100 + ep)
        done = False
        while not done:
            with torch.no_grad():
                a = actor(torch.as_tensor(o, dtype=torch.float32).unsqueeze(0))[0].numpy()
            o, r, term, trunc = env.step(a)
            total += r
            done = term or trunc
    return total / episodes


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--pipe", required=True)
    p.add_argument("--env", default="Hopper-v4")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, default=200000)
    p.add_argument("--start-steps", type=int, default=25000)
    p.add_argument("--eval-every", type=int, default=5000)
    p.add_argument("--out", required=True)
    a = p.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    env, eval_env = PipeEnv(a.pipe, a.env), PipeEnv(a.pipe, a.env)
    sd, ad = env.obs_dim, env.act_dim

    actor = Actor(sd, ad)
    actor_t = copy.deepcopy(actor)
    actor_opt = torch.optim.Adam(actor.parameters(), lr=3e-4)
    critic = Critic(sd, ad)
    critic_t = copy.deepcopy(critic)
    critic_opt = torch.optim.Adam(critic.parameters(), lr=3e-4)

    n = a.steps
    S = np.zeros((n, sd), np.float32)
    A = np.zeros((n, ad), np.float32)
    S2 = np.zeros((n, sd), np.float32)
    R = np.zeros((n, 1), np.float32)
    ND = np.zeros((n, 1), np.float32)

    it = 0
    out = open(a.out, "w")
    out.write("step,eval_return\n")
    o = env.reset(a.seed)
    ep = 0
    t0 = time.time()
    for t in range(n):
        if t % a.eval_every == 0:
            e = evaluate(actor, eval_env, a.seed)
            out.write(f"{t},{e:.3f}\n")
            out.flush()
            print(f"step {t} eval {e:.1f} ({time.time() - t0:.0f} s)", flush=True)
        if t < a.start_steps:
            act = rng.uniform(-1, 1, ad)
        else:
            with torch.no_grad():
                act = actor(torch.as_tensor(o, dtype=torch.float32).unsqueeze(0))[0].numpy()
            act = (act + rng.normal(0, 0.1, ad)).clip(-1, 1)
        o2, r, term, trunc = env.step(act)
        S[t], A[t], S2[t], R[t], ND[t] = o, act, o2, r, 0.0 if term else 1.0
        o = o2
        if term or trunc:
            ep += 1
            o = env.reset(a.seed + 1000 * ep)
        if t >= a.start_steps:
            it += 1
            ind = rng.integers(0, t + 1, size=256)
            s, ac = torch.from_numpy(S[ind]), torch.from_numpy(A[ind])
            s2, rr, nd = torch.from_numpy(S2[ind]), torch.from_numpy(R[ind]), torch.from_numpy(ND[ind])
            with torch.no_grad():
                noise = (torch.randn_like(ac) * 0.2).clamp(-0.5, 0.5)
                a2 = (actor_t(s2) + noise).clamp(-1.0, 1.0)
                y = rr + nd * 0.99 * torch.min(*critic_t(s2, a2))
            q1, q2 = critic(s, ac)
            loss = F.mse_loss(q1, y) + F.mse_loss(q2, y)
            critic_opt.zero_grad()
            loss.backward()
            critic_opt.step()
            if it % 2 == 0:
                al = -critic.q1(s, actor(s)).mean()
                actor_opt.zero_grad()
                al.backward()
                actor_opt.step()
                with torch.no_grad():
                    for q, tq in zip(critic.parameters(), critic_t.parameters()):
                        tq.mul_(0.995).add_(0.005 * q)
                    for q, tq in zip(actor.parameters(), actor_t.parameters()):
                        tq.mul_(0.995).add_(0.005 * q)
    e = evaluate(actor, eval_env, a.seed)
    out.write(f"{n},{e:.3f}\n")
    print(f"step {n} eval {e:.1f} ({time.time() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
