#!/usr/bin/env bash
# Reproducible sweeps behind scenarios/tuned-params.toml and scenarios/order3.toml.
#
#   CPSLOOP=/path/to/cpsloop scenarios/tune.sh table   # the numbers of the tuning report
#   CPSLOOP=... scenarios/tune.sh grid                  # γ_1 × μ_1 grid around the tuned point
#   CPSLOOP=... scenarios/tune.sh sens [FILE.toml]      # one-at-a-time ×0.5/×0.7/×1.4/×2 scan
#
# Each run is `cpsloop sim --scenario <generated file> --out <tmp dir>`; the generated file is
# FILE.toml (default tuned-params.toml) with one controller parameter changed. Two sims run
# in parallel (JOBS=N to change). Python 3.11+ standard library only (tomllib).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
export CPSLOOP="${CPSLOOP:-cpsloop}" HERE JOBS="${JOBS:-2}"
exec python3 - "$@" <<'PY'
import copy, json, os, subprocess, sys, tempfile, tomllib
from concurrent.futures import ThreadPoolExecutor

CPS, HERE, JOBS = os.environ["CPSLOOP"], os.environ["HERE"], int(os.environ["JOBS"])
WORK = tempfile.mkdtemp(prefix="cpsloop-tune-")

def dump(d, prefix=""):
    """Minimal TOML writer for nested tables of scalars, strings and lists."""
    def val(v):
        if isinstance(v, bool): return "true" if v else "false"
        if isinstance(v, str): return json.dumps(v)
        if isinstance(v, list): return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)
    out = [f"{k} = {val(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            name = f"{prefix}{k}"
            out.append(f"\n[{name}]")
            out.append(dump(v, name + "."))
    return "\n".join(out)

def load(path):
    with open(path, "rb") as f:
        s = tomllib.load(f)
    # Make a relative attack profile path absolute (the generated file lives elsewhere).
    a = s.get("attack")
    if a and (a.endswith(".toml") and not os.path.isabs(a)):
        s["attack"] = os.path.join(os.path.dirname(os.path.abspath(path)), a)
    return s

def params(s):
    return s.setdefault("controller", {}).setdefault("params", {})

def sim(scen, args=()):
    d = tempfile.mkdtemp(dir=WORK)
    f = os.path.join(d, "s.toml")
    with open(f, "w") as fh:
        fh.write(dump(scen) + "\n")
    subprocess.run([CPS, "sim", "--scenario", f, *args, "--out", d],
                   capture_output=True, text=True)
    try:
        with open(os.path.join(d, "summary.json")) as fh:
            return json.load(fh)
    except OSError:
        return None

def row(label, s):
    if s is None:
        return f"{label:<44} ERROR"
    return (f"{label:<44} diverged={str(s['diverged']).lower():<5} "
            f"max|x|={s['max_abs_x_last_half']:.4f} tx={s['transmissions']:>5} "
            f"iae={s['iae']:.3f}")

def parallel(jobs):
    """jobs: list of (label, scenario, args)."""
    with ThreadPoolExecutor(JOBS) as ex:
        res = list(ex.map(lambda j: (j[0], sim(j[1], j[2])), jobs))
    for label, s in res:
        print(row(label, s), flush=True)
    return res

def table():
    t = load(os.path.join(HERE, "tuned-params.toml"))
    p = load(os.path.join(HERE, "tuned-params.toml")); params(p).clear()
    p["controller"]["preset"] = "paper"
    o3 = load(os.path.join(HERE, "order3.toml"))
    print("## n = 2, paper example")
    parallel([
        ("paper preset, switching", p, []),
        ("tuned, switching", t, []),
        ("tuned, switching, --attack none", t, ["--attack", "none"]),
        ("tuned, switching, --seed 7", t, ["--seed", "7"]),
        ("tuned, switching, --steps 80000", t, ["--steps", "80000"]),
        ("tuned, --etm time", t, ["--etm", "time"]),
        ("tuned, --etm fixed", t, ["--etm", "fixed"]),
        ("tuned, --etm relative", t, ["--etm", "relative"]),
        ("tuned, --controller baseline", t, ["--controller", "baseline"]),
        ("tuned, --controller baseline --attack none", t,
         ["--controller", "baseline", "--attack", "none"]),
    ])
    print("## n = 3, order3.toml")
    parallel([
        ("order3, switching", o3, []),
        ("order3, --attack none", o3, ["--attack", "none"]),
        ("order3, --steps 20000", o3, ["--steps", "20000"]),
        ("order3, --steps 80000", o3, ["--steps", "80000"]),
        ("order3, --etm time", o3, ["--etm", "time"]),
        ("order3, --etm fixed", o3, ["--etm", "fixed"]),
        ("order3, --etm relative", o3, ["--etm", "relative"]),
        ("order3, --controller baseline", o3, ["--controller", "baseline"]),
    ])

def set_param(s, key, value):
    q = params(s)
    parts = key.split(".")
    for k in parts[:-1]:
        q = q.setdefault(k, {})
    q[parts[-1]] = value

def get_param(s, key):
    q = params(s)
    for k in key.split("."):
        q = q[k]
    return q

def sens(path):
    base = load(path)
    jobs = [("base", base, [])]
    flat = []
    def walk(d, pre=""):
        for k, v in d.items():
            if isinstance(v, dict): walk(v, pre + k + ".")
            else: flat.append(pre + k)
    walk(params(base))
    for key in flat:
        v = get_param(base, key)
        if isinstance(v, str): continue
        for f in (0.5, 0.7, 1.4, 2.0):
            if isinstance(v, list):
                for i in range(len(v)):
                    s = copy.deepcopy(base); w = list(v); w[i] = v[i] * f
                    set_param(s, key, w); jobs.append((f"{key}[{i}] x{f}", s, []))
            else:
                s = copy.deepcopy(base); set_param(s, key, v * f)
                jobs.append((f"{key} x{f}", s, []))
    parallel(jobs)

def grid():
    base = load(os.path.join(HERE, "tuned-params.toml"))
    jobs = []
    for g in (0.0005, 0.001, 0.002, 0.005, 0.01):
        for m in (0.02, 0.04, 0.1, 0.2, 0.5):
            s = copy.deepcopy(base)
            set_param(s, "gamma1", g); set_param(s, "etm.mu1", m)
            jobs.append((f"gamma1={g} mu1={m}", s, []))
    parallel(jobs)

cmd = sys.argv[1] if len(sys.argv) > 1 else "table"
if cmd == "table": table()
elif cmd == "grid": grid()
elif cmd == "sens": sens(sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "tuned-params.toml"))
else: sys.exit(f"unknown command {cmd!r}: table | grid | sens [FILE]")
PY
