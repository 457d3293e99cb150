"""Fingerprints of a scene's compiled kernel: is a default still the code it was?

    python benchmarks/kernel_asm.py [--set KEY=VALUE ...] [--scenes jkr,sintered,rough,jkr3d] [--dump DIR] [--loops]

Builds the standard collision (2 x 64 grains: the code does not depend on the
size) of each scene, compiles its kernel in fresh caches (a temporary
``GRAINSIM_CACHE_DIR``, so numba compiles and can show the assembly) and
prints, per kernel function that runs every step (``run_chunk`` and the
contact passes), the SHA-256 of its assembly with the per-build noise
normalised away (labels, the module's hashed file name, numba's per-process
function numbers, constant-pool and stack offsets), plus that of the generated kernel source. Run it at two
commits (or with an option at its default and without it): equal hashes mean
the same instructions. ``--dump`` writes the normalised assembly there, for a
diff when they are not. ``rough`` is the sintered scene with the rough
contact (its laws are the JKR ones); ``jkr3d`` the 3D JKR scene (not in the
default list). ``--loops`` adds, per function, its vectorised loops (a block
that jumps back to itself, with at least VECTOR_LOOP vector instructions): their
instructions, vector instructions, stack loads and stores (register spills and
reloads, constants kept on the stack), divisions and square roots, and, when
``llvm-mca`` is on the path, its estimate of cycles per iteration for this
host's CPU (a static model: the order of the instructions, their latencies and
the processor's pipes and window; no caches), for comparing variants of a loop
without timing them.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

FUNCTIONS = ("run_chunk", "contact_forces", "contact_forces_steady", "steady_forces", "compute_forces", "forces",
             "elastic_energies")
"""Of both kernels (a function the scene's kernel does not have is left out: the 3D kernel has no
``contact_forces``, the 2D one no ``contact_forces_steady``)."""

SCENES = {
    "jkr": [],
    "sintered": ["sinter.beta=0.7"],
    "rough": ["sinter.beta=0.7", "contacts.models.rough.f=0.1"],
    "jkr3d": ["collision.dimensions=3"],
}

VECTOR_LOOP = 32
"""Vector instructions from which a loop counts as vectorised in ``--loops``."""

NOISE = [
    (re.compile(r"\.LBB\d+_\d+|\.Ltmp\d+|\.LCPI\d+_\d+|\.Lfunc_end\d+|\.LJTI\d+_\d+"), "L"),
    (re.compile(r"_ZN[\w$.]*?kernel_[0-9a-f]{8,}[\w$.]*"), "SYM"),
    (re.compile(r"grainsim_kernel_[0-9a-f]+"), "KERNEL"),
    # numba numbers the functions it compiles in a process (B3v34B...): one more function shifts them.
    (re.compile(r"B\d+v\d+B"), "BvB"),
    (re.compile(r"-?\d+\(%rsp\)"), "STACK(%rsp)"),
    (re.compile(r"-?\d+\(%rbp\)"), "STACK(%rbp)"),
]


def cpu_name() -> str:
    """The CPU numba compiles for (its NUMBA_CPU_NAME, else the host's), as llvm-mca names it."""
    import llvmlite.binding as llvm
    import numba

    return numba.config.CPU_NAME or llvm.get_host_cpu_name()


def normalised(asm: str) -> str:
    lines = []
    for line in asm.splitlines():
        line = line.split("#")[0].rstrip()
        if not line or line.lstrip().startswith((".loc", ".file", ".p2align", ".cfi")):
            continue
        for pattern, repl in NOISE:
            line = pattern.sub(repl, line)
        lines.append(line)
    return "\n".join(lines)


STACK = re.compile(r"\((%rsp|%rbp)\)")
VECTOR = re.compile(r"%[yz]mm")


def vector_loops(asm: str, cpu: str | None) -> list[dict]:
    """The vectorised single-block loops of ``asm`` (not normalised: its labels tell the loops)."""
    out = []
    block, label = [], None
    for raw in asm.splitlines():
        line = raw.split("#")[0].strip()
        if not line or line.startswith("."):
            if line.endswith(":"):
                block, label = [], line[:-1]
            continue
        block.append(line)
        words = line.split()
        if label and words[0].startswith("j") and words[-1] == label:
            body = list(block)
            if sum(bool(VECTOR.search(x)) for x in body) >= VECTOR_LOOP:
                out.append(loop_summary(body, cpu))
    return out


def loop_summary(body: list[str], cpu: str | None) -> dict:
    stack = [x for x in body if STACK.search(x)]
    # AT&T order: a store is a move with its memory operand last; any other use of a stack slot reads it.
    stores = sum(x.startswith(("mov", "vmov")) and bool(STACK.search(x.rsplit(",", 1)[-1])) for x in stack)
    summary = {
        "instructions": len(body), "vector": sum(bool(VECTOR.search(x)) for x in body),
        "stack_loads": len(stack) - stores, "stack_stores": stores,
        "div_sqrt": sum(x.split()[0].startswith(("vdiv", "vsqrt")) for x in body),
    }
    mca = shutil.which("llvm-mca")
    if mca and cpu:
        text = "\n".join(x for x in body if not x.startswith("j") and "movabs" not in x) + "\n"
        done = subprocess.run([mca, f"-mcpu={cpu}", "-iterations=200"], input=text, capture_output=True, text=True)
        cycles = re.search(r"Total Cycles:\s+(\d+)", done.stdout)
        bound = re.search(r"Block RThroughput:\s+([\d.]+)", done.stdout)
        if cycles and bound:
            summary["mca_cycles_per_iteration"] = int(cycles.group(1)) / 200
            summary["mca_throughput_bound"] = float(bound.group(1))
    return summary


def fingerprints(overrides: list[str], dump: str | None, label: str, loops: bool = False) -> dict:
    import numpy as np  # noqa: F401  (imports before grainsim picks its caches)

    from benchmarks_common import standard_config  # type: ignore[import-not-found]
    from grainsim.api import prepare

    sim, _ = prepare(standard_config(False, 64, overrides=overrides))
    sim.advance(2)
    out = {"kernel_source": hashlib.sha256(open(sim.kernel.__file__).read().encode()).hexdigest()[:16]}
    for name in FUNCTIONS:
        dispatcher = getattr(sim.kernel, name, None)
        if dispatcher is None:
            continue
        asms = list(dispatcher.inspect_asm().values())
        text = "\n".join(normalised(asm) for asm in asms)
        out[name] = hashlib.sha256(text.encode()).hexdigest()[:16]
        if loops:
            found = [summary for asm in asms for summary in vector_loops(asm, cpu_name())]
            if found:
                out[f"{name}_loops"] = found
        if dump:
            os.makedirs(dump, exist_ok=True)
            with open(os.path.join(dump, f"{label}.{name}.s"), "w") as fh:
                fh.write(text)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--scenes", default="jkr,sintered,rough")
    parser.add_argument("--dump", default=None)
    parser.add_argument("--loops", action="store_true", help="summarise the vectorised loops (llvm-mca if present)")
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    a = parser.parse_args()
    if a.child:
        print(json.dumps(fingerprints(SCENES[a.child] + a.set, a.dump, a.child, a.loops)))
        return

    out = {}
    for scene in a.scenes.split(","):
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "GRAINSIM_CACHE_DIR": cache, "NUMBA_CACHE_DIR": os.path.join(cache, "numba"),
                   "GRAINSIM_NO_WARMUP": "1"}
            args = [sys.executable, __file__, "--child", scene] + [f"--set={s}" for s in a.set]
            if a.dump:
                args.append(f"--dump={a.dump}")
            if a.loops:
                args.append("--loops")
            done = subprocess.run(args, env=env, capture_output=True, text=True, check=True)
            out[scene] = json.loads(done.stdout.strip().splitlines()[-1])
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import common as benchmarks_common

    sys.modules["benchmarks_common"] = benchmarks_common
    main()
