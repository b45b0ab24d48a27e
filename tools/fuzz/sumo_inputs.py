#!/usr/bin/env python3
"""Fuzzes the SUMO inputs autocast hands to libsumo: mutations of a small .sumocfg, net and route set.

Each case copies a base configuration (sim/test/data/junction; also sumo-tools' game/cross when the
package is installed), applies 1-3 seeded mutations (an element replaced by <co/>, a line dropped or
doubled, an attribute value made empty, negative, huge, NaN or text, a tag left open, the file cut short,
stray bytes), and runs `autocast run --sumocfg` on it in a child process under a time limit.

The contract checked (README: bad input -> one line, exit 2, nothing stored; a failed run -> one line,
exit 1, a failed row): every case ends
  - ok:    exit 0 with one ok row stored;
  - clean: exit 2 with one line and no database file, or exit 1 with one line and one failed row.
Anything else is a finding (a signal that killed autocast itself, another exit code, more than one line,
a time-out, a database left by bad input). Findings are written to OUT/finding-N/ with the recipe that
makes them; a recipe copied into tools/fuzz/regressions/sumo_inputs/ is replayed by ctest.

  sumo_inputs.py fuzz AUTOCAST_BIN SECONDS [--seed N] [--out DIR]
  sumo_inputs.py replay AUTOCAST_BIN RECIPE.json...
"""
import argparse
import json
import os
import random
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

SOURCE_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BASES = {
    "junction": (os.path.join(SOURCE_DIR, "sim/test/data/junction"), "junction.sumocfg",
                 ["junction.sumocfg", "junction.net.xml", "junction.rou.xml"]),
    "cross": ("/usr/share/sumo/tools/game", "cross.sumocfg",
              ["cross.sumocfg", "cross/cross.net.xml", "cross/cross.rou.xml", "cross/cross.tls.add.xml",
               "input_additional.add.xml"]),
}
RUN_LIMIT_S = 60  # per case; the junction runs take about 1 s
VALUES = ["", "-1", "0", "1e308", "-1e308", "nan", "inf", "abc", "1,2", "99999999999", " ", "&amp;", "-0.0001"]
OPS = ["co", "drop", "double", "attr", "open_tag", "cut", "bytes"]


def available_bases():
    return [b for b, (d, cfg, files) in BASES.items() if all(os.path.exists(os.path.join(d, f)) for f in files)]


def copy_base(base, into):
    src, cfg, files = BASES[base]
    for f in files:
        os.makedirs(os.path.dirname(os.path.join(into, f)), exist_ok=True)
        shutil.copyfile(os.path.join(src, f), os.path.join(into, f))
    return os.path.join(into, cfg)


def draw_mutation(rng, base, text_of):
    """One mutation as a recipe step: explicit file, line and values, so a replay needs no RNG."""
    files = BASES[base][2]
    f = rng.choice(files)
    lines = text_of(f).split("\n")
    op = rng.choice(OPS)
    step = {"file": f, "op": op}
    tagged = [i for i, l in enumerate(lines) if l.strip().startswith("<") and not l.strip().startswith(("<?", "<!--"))]
    if not tagged:
        tagged = list(range(len(lines)))
    step["line"] = rng.choice(tagged)
    if op == "attr":
        step["value"] = rng.choice(VALUES)
        step["nth"] = rng.randrange(8)
    elif op == "cut":
        step["keep"] = rng.random()
    elif op == "bytes":
        step["bytes"] = [rng.randrange(256) for _ in range(rng.randrange(1, 6))]
    return step


def apply_step(text, step):
    lines = text.split("\n")
    i = min(step["line"], len(lines) - 1)
    op = step["op"]
    if op == "co":
        lines[i] = "<co/>"
    elif op == "drop":
        del lines[i]
    elif op == "double":
        lines.insert(i, lines[i])
    elif op == "attr":
        line = lines[i]
        quotes = [k for k, c in enumerate(line) if c == '"']
        pairs = list(zip(quotes[0::2], quotes[1::2]))
        if pairs:
            a, b = pairs[step["nth"] % len(pairs)]
            lines[i] = line[: a + 1] + step["value"] + line[b:]
    elif op == "open_tag":
        lines[i] = lines[i].replace("/>", ">")
    elif op == "cut":
        joined = "\n".join(lines)
        return joined[: int(len(joined) * step["keep"])]
    elif op == "bytes":
        pos = len("\n".join(lines[:i]))
        joined = "\n".join(lines)
        return joined[:pos] + "".join(chr(b) for b in step["bytes"]) + joined[pos:]
    return "\n".join(lines)


def materialise(recipe, into):
    cfg = copy_base(recipe["base"], into)
    for step in recipe["steps"]:
        path = os.path.join(into, step["file"])
        with open(path, encoding="latin-1") as fh:
            text = fh.read()
        with open(path, "w", encoding="latin-1") as fh:
            fh.write(apply_step(text, step))
    return cfg


def stored_rows(db):
    if not os.path.exists(db):
        return None
    try:
        con = sqlite3.connect("file:" + db + "?mode=ro", uri=True)
        rows = con.execute("SELECT status FROM runs").fetchall()
        con.close()
        return [r[0] for r in rows]
    except sqlite3.Error as e:
        return ["unreadable: %s" % e]


def run_case(binary, recipe, work):
    """Returns (verdict, detail): verdict is ok, clean or finding."""
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cfg = materialise(recipe, work)
    db = os.path.join(work, "r.sqlite")
    args = [binary, "run", "--sumocfg", cfg, "--set", "timeout_s=%d" % recipe.get("timeout_s", 10), "--db", db]
    args += ["--set", "mode=%s" % recipe["mode"]] if recipe.get("mode") else []
    env = dict(os.environ, SUMO_HOME=os.environ.get("SUMO_HOME", "/usr/share/sumo"))
    try:
        p = subprocess.run(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=RUN_LIMIT_S, env=env)
    except subprocess.TimeoutExpired:
        return "finding", "no end within %d s" % RUN_LIMIT_S
    err = p.stderr.decode("utf-8", "replace")
    rows = stored_rows(db)
    lines = err.count("\n")
    if p.returncode == 0:
        return ("ok", "") if rows == ["ok"] else ("finding", "exit 0 but stored %s" % rows)
    if p.returncode < 0:
        return "finding", "autocast itself died of signal %d: %s" % (-p.returncode, err.strip())
    if p.returncode == 2:
        if lines != 1:
            return "finding", "exit 2 with %d lines: %s" % (lines, err)
        if rows is not None:
            return "finding", "exit 2 but a database was left: %s" % rows
        return "clean", err.strip()
    if p.returncode == 1:
        if lines != 1:
            return "finding", "exit 1 with %d lines: %s" % (lines, err)
        if rows != ["failed"]:
            return "finding", "exit 1 but stored %s" % rows
        return "clean", err.strip()
    return "finding", "exit %d: %s" % (p.returncode, err.strip())


def fuzz(args):
    rng = random.Random(args.seed)
    bases = available_bases()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="autocast-sumo-fuzz.")
    counts = {"ok": 0, "clean": 0, "finding": 0}
    kinds = {}
    deadline = time.monotonic() + args.seconds
    n = 0
    try:
        while time.monotonic() < deadline:
            base = bases[n % len(bases)]
            src = BASES[base][0]

            def text_of(f, src=src):
                with open(os.path.join(src, f), encoding="latin-1") as fh:
                    return fh.read()

            recipe = {"base": base, "mode": rng.choice(["none", "none", "single"]), "steps": []}
            for _ in range(rng.randrange(1, 4)):
                recipe["steps"].append(draw_mutation(rng, base, text_of))
            verdict, detail = run_case(args.binary, recipe, os.path.join(tmp, "case"))
            counts[verdict] += 1
            if verdict == "clean":  # the kind of message: paths and numbers blanked
                kind = re.sub(r"-?\d[\d.e+-]*", "N", re.sub(r"'?/[^ ':,)]+'?", "F", detail))[:90]
                kinds[kind] = kinds.get(kind, 0) + 1
            if verdict == "finding":
                d = os.path.join(out, "finding-%d" % counts["finding"])
                shutil.rmtree(d, ignore_errors=True)
                shutil.copytree(os.path.join(tmp, "case"), d)
                with open(os.path.join(d, "recipe.json"), "w") as fh:
                    json.dump(dict(recipe, finding=detail), fh, indent=1)
                print("sumo_inputs: FINDING %s: %s" % (d, detail.strip()[:300]), file=sys.stderr)
            n += 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("sumo_inputs: %d cases in %d s (seed %d): %d ran, %d clean errors, %d findings" %
          (n, args.seconds, args.seed, counts["ok"], counts["clean"], counts["finding"]))
    for kind, k in sorted(kinds.items(), key=lambda kv: -kv[1])[:8]:
        print("  clean: %4d x %s" % (k, kind))
    return 1 if counts["finding"] else 0


def replay(args):
    tmp = tempfile.mkdtemp(prefix="autocast-sumo-replay.")
    bad = 0
    try:
        for path in args.recipes:
            with open(path) as fh:
                recipe = json.load(fh)
            if recipe["base"] not in available_bases():
                print("sumo_inputs: %s: base %s not installed, skipped" % (path, recipe["base"]))
                continue
            verdict, detail = run_case(args.binary, recipe, os.path.join(tmp, "case"))
            want = recipe.get("expect")
            ok = verdict != "finding" and (want is None or want in detail)
            print("sumo_inputs: %s: %s %s" % (os.path.basename(path), verdict if ok else "FAILED", detail[:200]))
            bad += 0 if ok else 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("fuzz")
    f.add_argument("binary")
    f.add_argument("seconds", type=int)
    f.add_argument("--seed", type=int, default=1)
    f.add_argument("--out", default="build/fuzz/sumo_inputs")
    r = sub.add_parser("replay")
    r.add_argument("binary")
    r.add_argument("recipes", nargs="+")
    a = ap.parse_args()
    return fuzz(a) if a.cmd == "fuzz" else replay(a)


if __name__ == "__main__":
    sys.exit(main())
