#!/usr/bin/env python3
"""What each hard condition of constraints/default.toml costs against Joe-Kuo Sobol'.

    python3 benches/peers/condition_cost.py [--seeds 3] [--rmse]
    python3 benches/peers/condition_cost.py --write-specs DIR

Solves default.toml and variants of it with some of its [[net]] tables
removed or loosened (written to a temporary directory; the bundled file is
not touched), seeds 1..N, and prints per variant the mean pairs and triples
sums at k = 16 (Sobol' dims 0-8: 71 / 310), on how many seeds every prefix
keeps issue 8's rule (max <= Sobol' + 1, sum <= 1.1x) and the whole scene
target (that, and k = 16 no worse than Sobol'), the Walsh figure of dims
0-3 and, with --rmse, the error study's 4D ratios (`merit_seeds.py`'s
functions, the same measures). Two four-dimensional specs (pixel and lens
only, merit orders 2-4 over those dims, --effort 4) isolate the lens pair.
"""
import argparse, os, sys, tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the repo
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from merit_seeds import ROOT, rmse, run, targets, walsh  # noqa: E402

PAIRS = {
    "lens": '["lens_u", "lens_v"]',
    "light": '["light_u", "light_v"]',
    "bsdf": '["bsdf_u", "bsdf_v"]',
}

FOUR = """base = 2
m = 16
rows = 32
dims = ["pixel_x", "pixel_y", "lens_u", "lens_v"]
seed = 1

[[net]]
dims = ["pixel_x", "pixel_y"]
%s
[merit]
orders = [2, 3, 4]
"""


def without(text, names):
    """default.toml with the [[net]] tables of these pairs removed."""
    parts = text.split("[[net]]")
    keep = [parts[0]] + [
        p for p in parts[1:] if not any(p.lstrip().startswith("dims = " + PAIRS[n]) for n in names)
    ]
    assert len(parts) - len(keep) == len(names), "a pair's table was not found"
    return "[[net]]".join(keep)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--rmse", action="store_true")
    ap.add_argument("--write-specs", metavar="DIR",
                    help="write the variants' specs to DIR (variant1.toml ...) and solve nothing")
    a = ap.parse_args()
    text = open(os.path.join(ROOT, "constraints", "default.toml")).read()
    loose = text.replace("dims = " + PAIRS["lens"] + "\n", "dims = " + PAIRS["lens"] + "\nt = 1\n", 1)
    assert loose != text
    variants = [
        ("default.toml", text, []),
        ("lens pair t <= 1", loose, []),
        ("no light, bsdf pairs", without(text, ["light", "bsdf"]), []),
        ("no lens pair", without(text, ["lens"]), []),
        ("pixel pair, time triple only", without(text, ["lens", "light", "bsdf"]), []),
        ("4 dims, pixel and lens pairs", FOUR % '\n[[net]]\ndims = ["lens_u", "lens_v"]\n', ["--effort", "4"]),
        ("4 dims, pixel pair only", FOUR % "", ["--effort", "4"]),
    ]
    if a.write_specs:
        os.makedirs(a.write_specs, exist_ok=True)
        for i, (name, spec_text, extra) in enumerate(variants, 1):
            path = os.path.join(a.write_specs, f"variant{i}.toml")
            with open(path, "w") as f:
                f.write(f"# {name}" + (f" (solve with {' '.join(extra)})" if extra else "") + "\n" + spec_text)
            print(path, "-", name)
        return
    print("variant | pairs / triples sum at k = 16 | rule at every prefix | whole target | Walsh 0-3 (orders 2/3/4)"
          + (" | RMSE 4D gaussian / oscillatory / product-peak" if a.rmse else ""))
    with tempfile.TemporaryDirectory() as tmp:
        for name, spec_text, extra in variants:
            spec = os.path.join(tmp, "spec.toml")
            with open(spec, "w") as f:
                f.write(spec_text)
            sums, rule, whole, ws, rs = [[], []], 0, 0, [], []
            for seed in range(1, a.seeds + 1):
                net = os.path.join(tmp, "net.json")
                run(["solve", spec, "--seed", str(seed), "-o", net, "--quiet"] + extra)
                out, ratio, excess, ok = targets(net)
                for i, q in enumerate((2, 3)):
                    if q in out:
                        sums[i].append(out[q][1])
                rule += ratio <= 1.1 + 1e-12 and excess <= 1
                whole += ok
                ws.append(walsh(net, "0-3"))
                if a.rmse:
                    rs.append([g for _, g in sorted(rmse(net, tmp, dims=(4,)).items())])
            mean = lambda v: sum(v) / len(v)
            cols = lambda rows: " / ".join(f"{mean([r[i] for r in rows]):.2f}" for i in range(len(rows[0])))
            line = (f"{name} | {mean(sums[0]):.1f} / {mean(sums[1]):.1f} | {rule} of {a.seeds} | "
                    f"{whole} of {a.seeds} | {cols(ws)}")
            if a.rmse:
                line += f" | {cols(rs)}"
            print(line, flush=True)


if __name__ == "__main__":
    sys.exit(main())
