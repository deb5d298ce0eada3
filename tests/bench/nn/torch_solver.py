#!/usr/bin/env python3
"""PyTorch baseline for bench_nn: the paper's solver net (appendix A), same shapes as ours.

Prints ONE JSON line: frames/s of the training step (forward + backward + RMSProp over a
T+1 x B unroll; frames = T*B per step) and of batched inference (one step, batch B), for
each observation shape and thread count, plus which BLAS library is actually loaded.
Run with the system python (Debian python3-torch): /usr/bin/python3 torch_solver.py
"""
import argparse
import json
import time

import torch
import torch.nn as nn
import torch.nn.functional as F

# Shapes shared with bench_nn.cc (keep in sync): name -> (H, W, C, actions, goal dim).
SHAPES = {"72x96": (72, 96, 3, 45, 6), "22x22": (22, 22, 3, 4, 4)}


class Section(nn.Module):
    def __init__(self, cin, cout, blocks):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, 3, 1, 1)
        self.res = nn.ModuleList(
            nn.ModuleList([nn.Conv2d(cout, cout, 3, 1, 1), nn.Conv2d(cout, cout, 3, 1, 1)])
            for _ in range(blocks))

    def forward(self, x):
        x = F.max_pool2d(self.conv(x), 3, 2, 1)
        for c1, c2 in self.res:
            x = x + c2(F.relu(c1(F.relu(x))))
        return x


class Solver(nn.Module):
    def __init__(self, h, w, c, actions, goal_dim, channels=(16, 32, 32), blocks=2, torso=256,
                 goal_embed=64, lstm=256, policy_hidden=64, value_hidden=128):
        super().__init__()
        secs, cin = [], c
        for ch in channels:
            secs.append(Section(cin, ch, blocks))
            cin = ch
            h, w = (h - 1) // 2 + 1, (w - 1) // 2 + 1
        self.sections = nn.ModuleList(secs)
        self.torso = nn.Linear(cin * h * w, torso)
        self.goal = nn.Linear(goal_dim, goal_embed)
        self.lstm = nn.LSTMCell(torso + goal_embed, lstm)
        self.pi = nn.Sequential(nn.Linear(lstm, policy_hidden), nn.ReLU(), nn.Linear(policy_hidden, actions))
        self.v = nn.Sequential(nn.Linear(lstm, value_hidden), nn.ReLU(), nn.Linear(value_hidden, 1))
        self.lstm_size = lstm

    def features(self, obs, goal):
        # obs uint8 [N, H, W, C] -> float / 255, NCHW.
        x = obs.permute(0, 3, 1, 2).float().div_(255.0)
        for s in self.sections:
            x = s(x)
        x = F.relu(self.torso(F.relu(x).flatten(1)))
        return torch.cat([x, F.relu(self.goal(goal))], 1)

    def unroll(self, obs, goals, starts, state):
        # obs [T+1, B, H, W, C]; the CNN runs once over all frames, the LSTM loops over time.
        t1, b = obs.shape[0], obs.shape[1]
        feats = self.features(obs.flatten(0, 1), goals.flatten(0, 1)).view(t1, b, -1)
        h, c = state[:, :self.lstm_size], state[:, self.lstm_size:]
        outs = []
        for t in range(t1):
            keep = (1.0 - starts[t]).unsqueeze(1)
            h, c = self.lstm(feats[t], (h * keep, c * keep))
            outs.append(h)
        core = torch.stack(outs).flatten(0, 1)
        return self.pi(core).view(t1, b, -1), self.v(core).view(t1, b)

    def step(self, obs, goal, start, state):
        keep = (1.0 - start).unsqueeze(1)
        h, c = state[:, :self.lstm_size] * keep, state[:, self.lstm_size:] * keep
        h, c = self.lstm(self.features(obs, goal), (h, c))
        return self.pi(h), self.v(h).squeeze(1), torch.cat([h, c], 1)


def best_seconds(fn, min_calls, min_seconds):
    """One warm-up call, then at least min_calls calls and min_seconds; the fastest call
    (the cores are shared: the minimum is the stable figure). Same rule as bench_nn."""
    fn()
    best, total, calls = float("inf"), 0.0, 0
    while calls < min_calls or total < min_seconds:
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best, total, calls = min(best, dt), total + dt, calls + 1
    return best


def loaded_blas():
    libs = set()
    with open("/proc/self/maps") as f:
        for line in f:
            p = line.split()[-1]
            if "blas" in p.lower():
                libs.add(p.rsplit("/", 1)[-1])
    return sorted(libs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--unroll", type=int, default=20)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--shapes", default="72x96,22x22")
    ap.add_argument("--train_iters", type=int, default=3)
    ap.add_argument("--infer_iters", type=int, default=20)
    ap.add_argument("--min_seconds", type=float, default=2.0)
    args = ap.parse_args()
    torch.manual_seed(1)
    T, B = args.unroll, args.batch
    out = {"bench": "torch_solver", "torch": torch.__version__, "unroll": T, "batch": B}
    cfg = torch.__config__.show()
    out["blas_info"] = cfg.split("BLAS_INFO=")[1].split(",")[0] if "BLAS_INFO=" in cfg else "?"
    # Debian builds against the generic libblas.so.3 and the alternatives system swaps in
    # OpenBLAS, so BLAS_INFO stays "generic": the loaded library is what counts.
    torch.ones(64, 64) @ torch.ones(64, 64)
    out["blas_loaded"] = loaded_blas()
    out["openblas"] = any("openblas" in l for l in out["blas_loaded"])
    for threads in [int(t) for t in args.threads.split(",")]:
        torch.set_num_threads(threads)
        for name in args.shapes.split(","):
            h, w, c, actions, goal_dim = SHAPES[name]
            net = Solver(h, w, c, actions, goal_dim)
            opt = torch.optim.RMSprop(net.parameters(), lr=2e-4, alpha=0.99, eps=0.01)
            obs = torch.randint(0, 256, (T + 1, B, h, w, c), dtype=torch.uint8)
            goals = torch.rand(T + 1, B, goal_dim)
            starts = (torch.rand(T + 1, B) < 0.05).float()
            state = torch.zeros(B, 2 * net.lstm_size)
            wl = torch.randn(T + 1, B, actions)

            def train():
                logits, values = net.unroll(obs, goals, starts, state)
                # A stand-in for the V-trace loss with the same graph shape (both heads used).
                loss = (logits * wl).sum() + 0.5 * (values ** 2).sum()
                opt.zero_grad(set_to_none=False)
                loss.backward()
                opt.step()

            sec = best_seconds(train, args.train_iters, args.min_seconds)
            out[f"train_{name}_t{threads}_fps"] = round(T * B / sec, 2)
            iobs, igoal = obs[0].contiguous(), goals[0].contiguous()
            istart, istate = starts[0].contiguous(), torch.zeros(B, 2 * net.lstm_size)

            def infer():
                with torch.no_grad():
                    net.step(iobs, igoal, istart, istate)

            sec = best_seconds(infer, args.infer_iters, args.min_seconds / 2)
            out[f"infer_{name}_t{threads}_fps"] = round(B / sec, 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
