#!/usr/bin/env python3
"""The baseline a user would write instead of our system: one synchronous PyTorch process, A2C
on its own rollouts, with the config's solver net (the layer sizes of common/models/solver_net.h
for the config's solver.* keys, the PyTorch model of the NN benchmark, tests/bench/nn/
torch_solver.py) on our environments: env_pipe (env_pipe.cc) steps the config's actor.num_envs
envs exactly as our actor does, and this process drives it over a pipe, one batch of actions per
step. Per update: actor.unroll_length steps of batched inference (no gradient), then one
forward + backward over the (T+1) x B unroll and one RMSProp step (learner.* rates, discount,
baseline and entropy costs, gradient clip), B = actor.num_envs trajectories (the config's
learner.batch_size when they match, which the script checks).

Prints ONE JSON line: env steps/s over the timed updates (T x B per update, after --warmup
updates), the split of its wall time (inference, training, env inside env_pipe, the pipe's round
trips, the rest: rollout bookkeeping in Python), the episodes and their success, torch's version and loaded BLAS.

  tests/bench/system/torch_a2c.py --bin build/ci/bin [--config deploy/experiments/location/oracle.yaml]
      [--seconds 60] [--warmup 10] [--threads 2] [--set key=value ...]
"""
import argparse
import json
import os
import subprocess
import sys
import time

try:
    import numpy as np
    import torch
    import torch.nn.functional as F
except ModuleNotFoundError:
    # A python3 without torch (a pyenv one first on PATH): Debian's, which deploy/install_deps.sh
    # --bench gives torch and numpy.
    if os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") and os.path.exists("/usr/bin/python3"):
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, os.path.join(HERE, "..", "nn"))
from config_query import config_values  # noqa: E402
from torch_solver import Solver, loaded_blas  # noqa: E402

KEYS = ["actor.num_envs", "actor.unroll_length", "learner.batch_size", "solver.channels", "solver.blocks",
        "solver.torso", "solver.goal_embed", "solver.lstm", "solver.policy_hidden", "solver.value_hidden",
        "learner.learning_rate", "learner.rmsprop_decay", "learner.rmsprop_epsilon", "learner.grad_clip",
        "learner.discount", "learner.baseline_cost", "learner.entropy_cost", "actor.goal_source"]


class EnvPipe:
    """env_pipe as a child process: step(actions) -> the next frame's arrays (views of one buffer)."""

    def __init__(self, exe, config, sets, seed):
        cmd = [exe, "--config", config, "--seed", str(seed)]
        for kv in sets:
            cmd += ["--set", kv]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     bufsize=0)
        self.header = json.loads(self.proc.stdout.readline())
        k, o, g = self.header["envs"], self.header["obs_bytes"], self.header["goal_dim"]
        self.k = k
        sizes = [("obs", k * o, np.uint8), ("goal", k * g * 4, np.float32), ("start", k, np.uint8),
                 ("reward", k * 4, np.float32), ("done", k, np.uint8)]
        self.buf = bytearray(sum(n for _, n, _ in sizes))
        self.view = memoryview(self.buf)
        self.arrays, at = {}, 0
        for name, n, dt in sizes:
            self.arrays[name] = np.frombuffer(self.buf, dtype=dt, count=n // np.dtype(dt).itemsize, offset=at)
            at += n
        h, w, c = self.header["height"], self.header["width"], self.header["channels"]
        self.arrays["obs"] = self.arrays["obs"].reshape(k, h, w, c)
        self.arrays["goal"] = self.arrays["goal"].reshape(k, g)
        self._read()

    def _read(self):
        got = 0
        while got < len(self.buf):
            n = self.proc.stdout.readinto(self.view[got:])
            if not n:
                raise RuntimeError(f"env_pipe ended: {self.proc.stderr.read().decode().strip()}")
            got += n

    def step(self, actions):
        self.proc.stdin.write(actions.astype(np.int32).tobytes())
        self._read()

    def close(self):
        self.proc.stdin.close()
        self.proc.stdout.close()
        err = self.proc.stderr.read().decode()
        self.proc.wait(timeout=30)
        lines = [l for l in err.splitlines() if l.startswith("{")]
        return json.loads(lines[-1]) if lines else {}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default=os.environ.get("SSC_BIN", "build/release/bin"))
    ap.add_argument("--config", default="deploy/experiments/location/oracle.yaml")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--seconds", type=float, default=60.0, help="timed seconds (after the warm-up)")
    ap.add_argument("--warmup", type=int, default=10, help="untimed updates first")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    v = dict(zip(KEYS, config_values(a.bin, a.config, KEYS, a.set, "torch_a2c")))
    K, T, B = int(v["actor.num_envs"]), int(v["actor.unroll_length"]), int(v["learner.batch_size"])
    if K != B:
        sys.exit(f"torch_a2c: A2C on its own rollouts trains on actor.num_envs = {K} trajectories per update; "
                 f"the config's learner.batch_size is {B}: set them equal")
    env = EnvPipe(os.path.join(a.bin, "env_pipe"), a.config, a.set, a.seed)
    hd = env.header
    H, W, C, A, G = hd["height"], hd["width"], hd["channels"], hd["num_actions"], hd["goal_dim"]
    net = Solver(H, W, C, A, G, channels=[int(c) for c in v["solver.channels"].split(",")],
                 blocks=int(v["solver.blocks"]), torso=int(v["solver.torso"]), goal_embed=int(v["solver.goal_embed"]),
                 lstm=int(v["solver.lstm"]), policy_hidden=int(v["solver.policy_hidden"]),
                 value_hidden=int(v["solver.value_hidden"]))
    # Goals from [low, high] to [-1, 1] before the embedding, as our solver net does.
    low, high = torch.tensor(hd["goal_low"]), torch.tensor(hd["goal_high"])
    g_scale = 2.0 / (high - low)
    g_offset = -1.0 - low * g_scale
    opt = torch.optim.RMSprop(net.parameters(), lr=float(v["learner.learning_rate"]),
                              alpha=float(v["learner.rmsprop_decay"]), eps=float(v["learner.rmsprop_epsilon"]))
    gamma, clip = float(v["learner.discount"]), float(v["learner.grad_clip"])
    baseline_cost, entropy_cost = float(v["learner.baseline_cost"]), float(v["learner.entropy_cost"])
    L = net.lstm_size

    obs = torch.zeros(T + 1, K, H, W, C, dtype=torch.uint8)
    goals = torch.zeros(T + 1, K, G)
    starts = torch.zeros(T + 1, K)
    actions = torch.zeros(T, K, dtype=torch.long)
    rewards = torch.zeros(T, K)
    dones = torch.zeros(T, K)
    state = torch.zeros(K, 2 * L)
    e = {k: torch.from_numpy(arr) for k, arr in env.arrays.items()}  # views of the pipe's buffer

    def record(t):
        obs[t].copy_(e["obs"])
        goals[t].copy_(e["goal"] * g_scale + g_offset)
        starts[t].copy_(e["start"])

    record(0)
    timing = {"inference_s": 0.0, "train_s": 0.0, "env_call_s": 0.0}
    episodes = successes = 0

    def update():
        nonlocal state, episodes, successes
        state0 = state.clone()
        t0 = time.perf_counter()
        inference = 0.0
        for t in range(T):
            i0 = time.perf_counter()
            with torch.no_grad():
                logits, _, state = net.step(obs[t], goals[t], starts[t], state)
                a_t = torch.multinomial(F.softmax(logits, 1), 1).squeeze(1)
            inference += time.perf_counter() - i0
            actions[t] = a_t
            c0 = time.perf_counter()
            env.step(a_t.numpy())
            timing["env_call_s"] += time.perf_counter() - c0
            rewards[t].copy_(e["reward"])
            dones[t].copy_(e["done"])
            episodes += int(e["done"].sum())
            successes += int(((e["done"] > 0) & (e["reward"] > 0)).sum())
            record(t + 1)
        timing["inference_s"] += inference
        t1 = time.perf_counter()
        logits, values = net.unroll(obs, goals, starts, state0)
        with torch.no_grad():
            ret = values[T]
            returns = torch.zeros(T, K)
            for t in reversed(range(T)):
                ret = rewards[t] + gamma * (1.0 - dones[t]) * ret
                returns[t] = ret
        adv = returns - values[:T]
        logp = F.log_softmax(logits[:T], -1)
        pg = -(logp.gather(2, actions.unsqueeze(2)).squeeze(2) * adv.detach()).sum()
        baseline = 0.5 * baseline_cost * (adv ** 2).sum()
        entropy = entropy_cost * (logp.exp() * logp).sum()
        loss = pg + baseline + entropy
        opt.zero_grad(set_to_none=False)
        loss.backward()
        if clip > 0:
            torch.nn.utils.clip_grad_norm_(net.parameters(), clip)
        opt.step()
        # The last frame is the next unroll's first.
        obs[0].copy_(obs[T])
        goals[0].copy_(goals[T])
        starts[0].copy_(starts[T])
        timing["train_s"] += time.perf_counter() - t1
        return float(loss)

    for _ in range(a.warmup):
        update()
    timing = {k: 0.0 for k in timing}
    episodes = successes = 0
    updates, loss = 0, 0.0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < a.seconds:
        loss = update()
        updates += 1
    wall = time.perf_counter() - t0
    stats = env.close()
    steps_timed = updates * T * K
    # env_pipe reports its env seconds over all its steps: the timed steps' share, pro rata.
    env_s = stats.get("env_s", 0.0) * steps_timed / max(1, stats.get("steps", 1))
    out = {"bench": "torch_a2c", "config": a.config, "torch": torch.__version__, "threads": a.threads,
           "blas_loaded": loaded_blas(), "envs": K, "unroll_length": T, "updates": updates,
           "env_steps": steps_timed, "seconds": round(wall, 2), "env_steps_per_s": round(steps_timed / wall, 1),
           "time_split": {"inference": round(timing["inference_s"] / wall, 3),
                          "train": round(timing["train_s"] / wall, 3),
                          "env": round(env_s / wall, 3),
                          "pipe": round((timing["env_call_s"] - env_s) / wall, 3),
                          "rest": round(1 - (timing["inference_s"] + timing["train_s"] + timing["env_call_s"]) / wall, 3)},
           "episodes": episodes, "success": round(successes / episodes, 3) if episodes else None,
           "final_loss": round(loss, 3),
           "parameters": sum(p.numel() for p in net.parameters())}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
