#!/usr/bin/python3
"""The WristCompass GRU in Python PyTorch: a loader for WristCompass model files
and the reference side of `wristcompass-bench model` (same network, same data).

Loading a model file from PyTorch (format: src/model/model_file.cc):

    import torch_reference as ref
    net, meta = ref.load_wristcompass_model("model.wcm")   # member 0
    six = net(windows)        # windows: (B, W, D) float32, normalised features
    R = ref.rotation_from_6d(six)   # (B, 3, 3), columns = Gram-Schmidt of 6D

`meta` holds the configuration and the feature statistics (mean, std): normalise
raw features as (f - mean) / std, then subtract the video's mean.
"""
import argparse
import json
import struct
import sys
import time

import numpy as np
import torch

MAGIC = b"WCMODEL\0"


class GruNet(torch.nn.Module):
    """2-layer GRU over a window, linear head on the last step to 6D."""

    def __init__(self, input_dim=4, hidden=128, layers=2):
        super().__init__()
        self.gru = torch.nn.GRU(input_dim, hidden, num_layers=layers, batch_first=True)
        self.head = torch.nn.Linear(hidden, 6)

    def forward(self, x):
        out, _ = self.gru(x)
        return self.head(out[:, -1])


class MlpNet(torch.nn.Module):
    def __init__(self, input_dim=126, hidden=256):
        super().__init__()
        self.mlp = torch.nn.Sequential(torch.nn.Linear(input_dim, hidden), torch.nn.ReLU(),
                                       torch.nn.Linear(hidden, hidden), torch.nn.ReLU(),
                                       torch.nn.Linear(hidden, 6))

    def forward(self, x):
        return self.mlp(x[:, -1])


def rotation_from_6d(six):
    a, b = six[:, 0:3], six[:, 3:6]
    c0 = torch.nn.functional.normalize(a, dim=1, eps=1e-8)
    c1 = b - (c0 * b).sum(1, keepdim=True) * c0
    c1 = torch.nn.functional.normalize(c1, dim=1, eps=1e-8)
    c2 = torch.cross(c0, c1, dim=1)
    return torch.stack([c0, c1, c2], dim=2)


def geodesic(ra, rb):
    cos = ((ra * rb).sum((1, 2)) - 1.0) * 0.5
    return torch.acos(torch.clamp(cos, -1.0 + 1e-6, 1.0 - 1e-6))


def load_wristcompass_model(path, member=0):
    """Returns (torch.nn.Module, header dict) for one member of a model file."""
    raw = open(path, "rb").read()
    if raw[:8] != MAGIC:
        raise ValueError(f"{path}: not a WristCompass model file")
    version, hlen = struct.unpack_from("<IQ", raw, 8)
    if version != 1:
        raise ValueError(f"{path}: unsupported format version {version}")
    header = json.loads(raw[20:20 + hlen])
    (plen,) = struct.unpack_from("<Q", raw, 20 + hlen)
    payload = np.frombuffer(raw, dtype="<f4", count=plen // 4, offset=28 + hlen)
    cfg = header["config"]
    dim = len(header["stats"]["mean"])
    if cfg["arch"] == "gru":
        net = GruNet(dim, cfg["hidden"], cfg["layers"])
    elif cfg["arch"] == "mlp":
        net = MlpNet(dim)
    else:
        raise ValueError(f"{path}: arch {cfg['arch']} has no torch module")
    state = {}
    for t in header["members"][member]["tensors"]:
        a = payload[t["offset"]:t["offset"] + t["count"]].reshape(t["shape"])
        state[t["name"]] = torch.from_numpy(a.copy())
    net.load_state_dict(state)
    net.eval()
    return net, header


def median(xs):
    return float(np.median(np.array(xs)))


def bench(args):
    torch.set_num_threads(args.threads)
    blob = np.fromfile(args.data, dtype="<f4")
    n, w, d = (int(v) for v in blob[:3])
    x = torch.from_numpy(blob[3:3 + n * w * d].reshape(n, w, d).copy())
    y = torch.from_numpy(blob[3 + n * w * d:3 + n * w * d + n * 9].reshape(n, 3, 3).copy())
    torch.manual_seed(0)
    net = GruNet(d)
    opt = torch.optim.Adam(net.parameters(), lr=5e-4)
    g = torch.Generator().manual_seed(0)
    epochs = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        perm = torch.randperm(n, generator=g)
        for s in range(0, n, args.batch):
            idx = perm[s:s + args.batch]
            opt.zero_grad()
            loss = geodesic(rotation_from_6d(net(x[idx])), y[idx]).mean()
            loss.backward()
            opt.step()
        epochs.append(time.perf_counter() - t0)
    net.eval()
    single = []
    with torch.no_grad():
        one = x[:1]
        for _ in range(20):
            rotation_from_6d(net(one))
        for _ in range(args.latency_repeats):
            t0 = time.perf_counter()
            rotation_from_6d(net(one))
            single.append(time.perf_counter() - t0)
        batch = x[:512]
        thr = []
        for _ in range(max(3, args.repeats)):
            t0 = time.perf_counter()
            rotation_from_6d(net(batch))
            thr.append(time.perf_counter() - t0)
    print(json.dumps({"epoch_s": median(epochs), "single_window_ms": 1e3 * median(single),
                      "windows_per_s": len(batch) / median(thr), "torch": torch.__version__,
                      "threads": args.threads}))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("bench", help="time the reference network on a data file")
    b.add_argument("--data", required=True)
    b.add_argument("--threads", type=int, default=1)
    b.add_argument("--batch", type=int, default=64)
    b.add_argument("--repeats", type=int, default=3)
    b.add_argument("--latency-repeats", type=int, default=300)
    pr = sub.add_parser("predict", help="6D outputs of a model file on a float32 windows file")
    pr.add_argument("model")
    pr.add_argument("windows", help="raw float32: B*W*D values")
    pr.add_argument("--window", type=int, required=True)
    args = p.parse_args()
    if args.cmd == "bench":
        bench(args)
    else:
        net, header = load_wristcompass_model(args.model)
        dim = len(header["stats"]["mean"])
        a = np.fromfile(args.windows, dtype="<f4").reshape(-1, args.window, dim)
        with torch.no_grad():
            R = rotation_from_6d(net(torch.from_numpy(a.copy())))
        json.dump(R.numpy().reshape(-1, 9).tolist(), sys.stdout)


if __name__ == "__main__":
    main()
