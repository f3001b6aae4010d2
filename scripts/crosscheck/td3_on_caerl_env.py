#!/usr/bin/python3
"""The reference TD3 (sfujim/TD3: TD3.py and main.py, as docs/algorithms/td3.md
describes them) in Python, trained on caerl's own C++ environment through scripts/crosscheck/env_pipe.

It separates the two halves of a learning result: if this program learns where `caerl train` does
not, the C++ agent or trainer is at fault; if it does not either, the environment (or the target).
Written for caerl; no code copied. Prints one line per evaluation and writes a CSV.

  /usr/bin/python3 scripts/crosscheck/td3_on_caerl_env.py --pipe build/release/env_pipe --env Hopper-v4 \
      --seed 0 --steps 200000 --out py_td3_hopper_s0.csv
"""
import argparse
import os
import struct
import subprocess
import sys
import time

import numpy as np
import torch

# the reference networks and update, shared with the benchmark's reference
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "bench"))
from td3_update import TD3  # noqa: E402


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

    td3 = TD3(sd, ad)
    actor = td3.actor

    n = a.steps
    S = np.zeros((n, sd), np.float32)
    A = np.zeros((n, ad), np.float32)
    S2 = np.zeros((n, sd), np.float32)
    R = np.zeros((n, 1), np.float32)
    ND = np.zeros((n, 1), np.float32)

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
            ind = rng.integers(0, t + 1, size=256)
            td3.update(torch.from_numpy(S[ind]), torch.from_numpy(A[ind]), torch.from_numpy(S2[ind]),
                       torch.from_numpy(R[ind]), torch.from_numpy(ND[ind]))
    e = evaluate(actor, eval_env, a.seed)
    out.write(f"{n},{e:.3f}\n")
    print(f"step {n} eval {e:.1f} ({time.time() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
