#!/usr/bin/env python3
"""Feeds randomly mutated OBJ, PLY and GLB files to `garmentgen inspect` and checks that none
crashes, hangs or gives an internal error: every run must exit 0 (a mesh) or 3 (bad input) with
at most one line on stderr.

usage: tools/mutation_probe.py GARMENTGEN [--count N] [--seed S] [--keep DIR]

Seeds are made by garmentgen itself (`shape`, written as .obj, .ply and .glb), so nothing
third-party is needed. Failing inputs are kept in DIR (default: a temporary folder, printed).
Exit status: 0 when every mutant behaved, 1 otherwise.
"""
import argparse
import os
import random
import re
import subprocess
import sys
import tempfile


def mutate(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        op = rng.randrange(9)
        if not b:
            b = bytearray(b"\0")
        i = rng.randrange(len(b))
        if op == 0:  # flip bits
            b[i] ^= 1 << rng.randrange(8)
        elif op == 1:  # random byte
            b[i] = rng.randrange(256)
        elif op == 2:  # truncate
            del b[rng.randrange(len(b)):]
        elif op == 3:  # delete a run
            del b[i:i + rng.randint(1, 64)]
        elif op == 4:  # duplicate a run
            j = min(len(b), i + rng.randint(1, 256))
            b[i:i] = b[i:j]
        elif op == 5:  # interesting integers as text
            b[i:i] = rng.choice([b"4294967299", b"-2147483649", b"1e309", b"nan", b"-1", b"0",
                                 b"99999999999999999999", b"2147483647", b"\n"])
        elif op == 6:  # interesting integers as little-endian binary
            b[i:i + 4] = rng.choice([b"\xff\xff\xff\xff", b"\x00\x00\x00\x80", b"\xff\xff\xff\x7f",
                                     b"\x00\x00\x00\x00"])
        elif op == 7:  # replace a number in the text by another
            m = list(re.finditer(rb"-?\d+(\.\d+)?", bytes(b)))
            if m:
                x = rng.choice(m)
                b[x.start():x.end()] = str(rng.choice([0, -1, 1, 3, 2 ** 31, 2 ** 32 + 3, -(2 ** 31) - 1,
                                                       10 ** 12, 65535, 65536])).encode()
        else:  # splice in a glTF URI that escapes
            b[i:i] = rng.choice([b'"uri":"../../etc/passwd",', b'"uri":"/etc/passwd",', b'"uri":"%2e%2e/x",'])
    return bytes(b)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("garmentgen")
    ap.add_argument("--count", type=int, default=100, help="mutants per format (default 100)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", default=None)
    ap.add_argument("--timeout", type=float, default=30.0)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="gg_mutation_probe_")
    keep = a.keep or os.path.join(work, "failures")
    os.makedirs(keep, exist_ok=True)
    seeds = {}
    for ext in ("obj", "ply", "glb"):
        path = os.path.join(work, "seed." + ext)
        subprocess.run([a.garmentgen, "shape", "tshirt", "--edge-length", "0.1", "--out", path], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(path, "rb") as f:
            seeds[ext] = f.read()
    codes = {}
    bad = 0
    for ext, seed in seeds.items():
        for k in range(a.count):
            path = os.path.join(work, f"mutant_{k}.{ext}")
            with open(path, "wb") as f:
                f.write(mutate(seed, rng))
            try:
                p = subprocess.run([a.garmentgen, "--quiet", "inspect", path], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, timeout=a.timeout)
                code, err = p.returncode, p.stderr.decode(errors="replace")
            except subprocess.TimeoutExpired:
                code, err = "hang", ""
            codes[(ext, code)] = codes.get((ext, code), 0) + 1
            ok = code in (0, 3) and err.count("\n") <= 1 and (code == 0 or err.startswith("garmentgen: error: "))
            if not ok:
                bad += 1
                kept = os.path.join(keep, f"{ext}_{k}_{code}.{ext}")
                os.replace(path, kept)
                print(f"FAIL {kept}: exit {code}: {err.strip()[:200]}", flush=True)
            else:
                os.remove(path)
    for (ext, code), n in sorted(codes.items(), key=str):
        print(f"{ext}: exit {code}: {n}")
    print(f"{sum(codes.values())} mutants, {bad} failures" + (f" (kept in {keep})" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
