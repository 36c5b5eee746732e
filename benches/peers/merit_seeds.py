#!/usr/bin/env python3
"""Issue 8's scene targets over several seeds, and optionally the error study.

    python3 benches/peers/merit_seeds.py SPEC [--seeds 8] [--args "--effort 2"] [--rmse]
    python3 benches/peers/merit_seeds.py --nets NET... [--rmse [--peers padded-sobol-owen]]

Solves SPEC with seeds 1..N (genmat from target/release), compares each net
with Joe-Kuo Sobol' (`genmat compare NET sobol --prefixes --json`) and prints,
per seed and on average: pairs and triples max/sum at the full size, the
worst net-sum / Sobol'-sum over every prefix, the largest net-max - Sobol'-max
over every prefix, and whether issue 8's scene target holds (full size: max
and sum no worse; every prefix: max <= Sobol' + 1, sum <= 1.1 x Sobol').
With --rmse it also runs `genmat report` (Owen scrambling, 32 replicates,
N = 2^4..2^16, gaussian / genz-oscillatory / genz-product-peak in 4D and 8D)
and prints the geometric mean over N of RMSE(net) / RMSE(Sobol'-Owen);
--peers adds built-in samplers to that study and prints their ratios too.
Always, it prints the Walsh figure of dims 0-3 and 0-7 (orders 2, 3, 4;
`genmat compare NET sobol --dims D --max-order 4 --json`): the geometric
mean over prefixes of net / Sobol', a proxy for those RMSE ratios that costs
milliseconds instead of the study's minute. With --nets it solves nothing
and prints the same for each net file given.
"""
import argparse, csv, json, math, os, shlex, subprocess, sys, tempfile, time
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GENMAT = os.path.join(ROOT, "target", "release", "genmat")


def run(args):
    return subprocess.run([GENMAT] + args, capture_output=True, text=True, check=True).stdout


def walsh(net, dims):
    d = json.loads(run(["compare", net, "sobol", "--dims", dims, "--max-order", "4", "--json"]))
    return [g for _, g in d["walsh"]["geomean"]] if d["walsh"] else []


def targets(net):
    d = json.loads(run(["compare", net, "sobol", "--prefixes", "--json"]))
    m, out, ok, ratio, excess = d["m"], {}, True, 0.0, -99
    for r in d["rows"]:
        if r["k"] == m:
            out[r["order"]] = (r["net_max"], r["net_sum"], r["base_max"], r["base_sum"])
            ok &= r["net_max"] <= r["base_max"] and r["net_sum"] <= r["base_sum"]
        excess = max(excess, r["net_max"] - r["base_max"])
        ok &= r["net_max"] <= r["base_max"] + 1
        if r["base_sum"] > 0:
            ratio = max(ratio, r["net_sum"] / r["base_sum"])
            ok &= r["net_sum"] <= 1.1 * r["base_sum"]
    return out, ratio, excess, ok


def rmse(net, tmp, dims=(4, 8), peers=()):
    """Per (integrand, dims): the geometric mean over N of RMSE / RMSE(Sobol'-Owen),
    for the net and, keyed by (sampler, integrand, dims), for each built-in peer."""
    study = os.path.join(tmp, "study.toml")
    with open(study, "w") as f:
        f.write(
            "samplers = %s\nmatrices = [%s]\nrandomize = [\"owen\"]\n"
            'integrands = ["gaussian", "genz-oscillatory", "genz-product-peak"]\n'
            "dims = %s\nmin_log2_n = 4\nmax_log2_n = 16\nreplicates = 32\nseed = 7\n"
            % (json.dumps(["sobol-owen"] + list(peers)), json.dumps(net), json.dumps(list(dims)))
        )
    out = os.path.join(tmp, "report")
    run(["report", study, "-o", out, "--quiet"])
    by = defaultdict(lambda: defaultdict(dict))
    for r in csv.DictReader(open(os.path.join(out, "results.csv"))):
        by[(r["integrand"], int(r["dims"]))][r["sampler"]][int(r["n"])] = float(r["rmse"])
    res = {}
    for key, v in sorted(by.items()):
        base = v.pop("sobol-owen")
        for name, vals in v.items():
            ns = [n for n in vals if n in base]
            g = math.exp(sum(math.log(vals[n] / base[n]) for n in ns) / len(ns))
            res[(name,) + key if name in peers else key] = g
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("spec", nargs="?")
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--args", default="")
    ap.add_argument("--rmse", action="store_true")
    ap.add_argument("--nets", nargs="+", metavar="NET")
    ap.add_argument("--peers", nargs="+", default=[], metavar="SAMPLER",
                    help="built-in samplers to put in the error study too (e.g. padded-sobol-owen)")
    a = ap.parse_args()
    if (a.spec is None) == (a.nets is None):
        ap.error("give SPEC or --nets NET...")
    sums, times, rm, wk = defaultdict(list), [], defaultdict(list), defaultdict(list)
    with tempfile.TemporaryDirectory() as tmp:
        for i, given in enumerate(a.nets or [None] * a.seeds):
            if given is None:
                seed = i + 1
                net = os.path.join(tmp, "net.json")
                t0 = time.perf_counter()
                run(["solve", a.spec, "--seed", str(seed), "-o", net, "--quiet"] + shlex.split(a.args))
                times.append(time.perf_counter() - t0)
                line = f"seed {seed}: {times[-1]:.2f} s"
            else:
                net = given
                line = net
            out, ratio, excess, ok = targets(net)
            for q, (nm, ns, bm, bs) in sorted(out.items()):
                sums[q].append(ns)
                line += f"  order {q} {nm}/{ns} (Sobol' {bm}/{bs})"
            line += f"  worst prefix ratio {ratio:.3f}  max excess {excess:+d}  target {'met' if ok else 'not met'}"
            for dims in ["0-3", "0-7"]:
                w = walsh(net, dims)
                wk[dims].append(w)
                line += f"  Walsh {dims} " + "/".join(f"{g:.2f}" for g in w)
            if a.rmse:
                for key, g in rmse(net, tmp, peers=a.peers).items():
                    rm[key].append(g)
                    if len(key) == 2:
                        line += f"  {key[0]}/{key[1]}D {g:.2f}"
            print(line, flush=True)
    for key, v in sorted(rm.items()):
        if len(key) == 3:
            print(f"  RMSE ratio of {key[0]} {key[1]}/{key[2]}D: {min(v):.2f}-{max(v):.2f} (mean {sum(v) / len(v):.2f})")
    if a.nets:
        return
    mean = "  ".join(f"order {q} sum {sum(v) / len(v):.1f}" for q, v in sorted(sums.items()))
    print(f"mean over {a.seeds} seeds: {mean}  time {sum(times) / len(times):.2f} s")
    for dims, ws in sorted(wk.items()):
        if ws and all(ws):
            means = [sum(w[i] for w in ws) / len(ws) for i in range(len(ws[0]))]
            print(f"  Walsh figure dims {dims}, orders 2-4, mean over seeds: " + " / ".join(f"{g:.2f}" for g in means))
    for key, v in sorted(rm.items()):
        if len(key) == 2:
            print(f"  RMSE ratio {key[0]}/{key[1]}D: {min(v):.2f}-{max(v):.2f} (mean {sum(v) / len(v):.2f})")


if __name__ == "__main__":
    sys.exit(main())
