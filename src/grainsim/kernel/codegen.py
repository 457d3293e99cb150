"""Specialise the kernel template to the contact models of one scene.

The generated module calls each model's jitted functions directly (numba
inlines them like hand-written code); a model the scene does not name is not
imported, so none of its code is compiled or run. Dispatcher objects passed
as arguments or captured by closures would do the same job at run time, but
numba's on-disk cache misses on both in a new process (checked with numba
0.68), which would recompile the kernel at every start; a generated module
on disk caches like any other.

The module's file name hashes its source, and it lives in a folder named
after the fingerprint of all grainsim and plugin sources
(:func:`grainsim.jit.source_fingerprint`), so editing any of them gives a new
kernel (numba's own cache only watches the file a function is defined in).
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
from pathlib import Path

import numba

from grainsim.jit import cache_root, source_fingerprint
from grainsim.kernel import template, template3d

_LOADED: dict[str, object] = {}


def cache_dir() -> Path:
    """Where generated kernels live: the grainsim cache folder, under the source fingerprint."""
    path = cache_root() / "kernels" / source_fingerprint()
    path.mkdir(parents=True, exist_ok=True)
    return path


def _target(spec: str):
    module, _, name = spec.partition(":")
    return module, name


def _replace_block(source: str, name: str, body: list[str]) -> str:
    """``source`` with every block between the markers of ``name`` replaced by ``body``."""
    start = f"# <generated:{name}>"
    end = f"# </generated:{name}>"
    parts = source.split(start)
    out = parts[0]
    for part in parts[1:]:
        _, tail = part.split(end, 1)
        indent = out[out.rfind("\n") + 1 :]
        out += ("\n" + indent).join([start] + body + [end]) + tail
    return out


def _dispatch(models, call: str, returns: bool) -> list[str]:
    """An if/elif chain over model ids, one ``call`` (formatted with the id) each."""
    if len(models) == 1:
        return [("return " if returns else "") + call.format(i=0)]
    lines = []
    for i in range(len(models)):
        keyword = "if" if i == 0 else "elif"
        if returns and i == len(models) - 1:
            lines.append("return " + call.format(i=i))
        else:
            lines.append(f"{keyword} mid == {i}:")
            lines.append("    " + ("return " if returns else "") + call.format(i=i))
    return lines


GEOMETRY = "cgeom[G_RI, b], cgeom[G_RJ, b], " + ", ".join(
    f"cgeom[G_{row}, b]" for row in ("DIST", "NCX", "NCY", "N1X", "N1Y", "N2X", "N2Y")
)


def _indented(lines: list[str], levels: int) -> list[str]:
    return ["    " * levels + line for line in lines]


def _steady_loops(models) -> list[str]:
    """One loop over the contacts per model with a steady force (masked when the scene has several),
    and for a model with a ``steady_plain`` law, ``steady_force`` on the contacts that declined, or,
    with ``steady_cut_due`` and many contacts due a cut, ``steady_force`` alone."""
    lines = []
    several = len(models) > 1
    for i, model in enumerate(models):
        if not model.has("steady_force"):
            continue
        results = {"S_FN": "fn", "S_FT": "ft", "S_M1": "m1", "S_M2": "m2", "HANDLED": "1.0 if handled else 0.0",
                   "S_VALUE": "value"}
        outputs = "fn, ft, m1, m2, handled, value"
        cuts = {}
        if model.steady_cut is not None:
            outputs += ", cut, n1x, n1y, n2x, n2y, loss"
            cuts = {"HANDLED": "(2.0 if cut else 1.0) if handled else 0.0", "S_LOSS": "loss", "S_N1X": "n1x",
                    "S_N1Y": "n1y", "S_N2X": "n2x", "S_N2Y": "n2y"}

        def body(role):
            # Into the flat view, at constant row offsets: LLVM then sees that the rows
            # cannot overlap and needs no run-time alias check per row (with 11 rows
            # of a (rows, B) array it gave up vectorising). steady_plain cuts nothing:
            # the rows of a cut, read only after one, are left alone.
            rows = results if role == "steady_plain" else {**results, **cuts}
            return [f"{outputs} = {role}_{i}(mdata[{i}], cstate, k, {GEOMETRY})"] + [
                f"steady[{row} * FORCE_BLOCK + b] = {value}" for row, value in rows.items()]

        def block(body_lines, mask):
            # k unsigned: a signed index gets numba's negative-index wraparound,
            # which LLVM cannot vectorise (measured: 11 against 3.4 ns per contact).
            head = ["for b in range(stop - start):", "    k = np.uint64(start + b)"]
            if several and mask:
                # Masked stores: LLVM vectorises the loop over all contacts.
                return head + [f"    if cmodel[k] == {i}:"] + _indented(body_lines, 2)
            return head + _indented(body_lines, 1)

        def listed(declined, role, otherwise):
            # A few contacts: a loop over their columns only (template.steady_forces).
            return [
                f"few = model_columns(cmodel, start, stop, {i}, columns, csteady[HANDLED], {declined})",
                "if few * MINORITY < stop - start:",
                "    for c in range(few):",
                "        b = columns[c]",
                "        k = np.uint64(start + b)",
                *_indented(body(role), 2),
                "else:",
                *_indented(otherwise, 1),
            ]

        whole = block(body("steady_force"), True)
        if model.has("steady_plain"):
            plain = block(body("steady_plain"), True) + listed(True, "steady_force", whole)
            if model.has("steady_cut_due"):
                # Many contacts due a cut (template.ROLLING): steady_force alone, one pass.
                mask = f" & (cmodel[k] == {i})" if several else ""
                due = [f"due += steady_cut_due_{i}(mdata[{i}], cstate, k, {GEOMETRY}){mask}"]
                plain = ["due = np.int64(0)", *block(due, False), "if due * ROLLING > stop - start:",
                         *_indented(whole, 1), "else:", *_indented(plain, 1)]
            whole = plain
        # A block without contacts of the model skips its loops, a block with few loops over their columns.
        loops = listed(False, "steady_force", whole) if several else whole
        if model.steady_slot is not None:
            # The new steady slot of the contacts handled, after the model's loops (a second
            # steady_force over the block reads the old one): a loop LLVM vectorises, where the
            # sums stored it per contact.
            loops += block([
                "if steady[HANDLED * FORCE_BLOCK + b] != 0.0:",
                f"    cstate[{model.slots.index(model.steady_slot)}, k] = steady[S_VALUE * FORCE_BLOCK + b]",
            ], True)
        lines += [f"if present & {1 << i}:"] + _indented(loops, 1) if several else loops
    if any("columns" in line for line in lines):
        lines.insert(0, "columns = cgeom[G_COLUMNS].view(np.int64)")
    return lines or ["pass"]


def _steady_loops3(models) -> list[str]:
    """The 3D kernel's steady loops (grainsim.kernel.template3d.steady_forces): one per model with
    a 3D ``steady_force``, over the whole block; when the scene has several models, skipped for a
    block without the model's contacts, over their columns only when they are a minority, else
    masked by the model."""
    lines = []
    several = len(models) > 1
    for i, model in enumerate(models):
        if not model.has("steady_force"):
            continue
        body = [
            "ri, rj, dist, nc, n1, n2, t1, t2 = column(geom, table, k, b)",
            f"f, m1, m2, handled, value = steady_force_{i}(mdata[{i}], cstate, k, ri, rj, dist, nc, n1, n2, t1, t2)",
            "put_steady(steady, b, f, m1, m2, handled, value)",
        ]
        # k unsigned, as in 2D: a signed index gets numba's wraparound, which LLVM cannot vectorise.
        loop = ["for b in range(stop - start):", "    k = np.uint64(start + b)"]
        if not several:
            lines += loop + _indented(body, 1)
            continue
        # As in 2D, a model with few of the block's contacts loops over their columns only
        # (the JKR contacts among a sintered aggregate's necks), else masked over the block.
        lines += [f"if present & {1 << i}:"] + _indented([
            f"few = model_columns(cmodel, start, stop, {i}, columns, steady, False)",
            "if few * MINORITY < stop - start:",
            "    for c in range(few):",
            "        b = columns[c]",
            "        k = np.uint64(start + b)",
            *_indented(body, 2),
            "else:",
            *_indented(loop + [f"    if cmodel[k] == {i}:"] + _indented(body, 2), 1),
        ], 1)
    if several:
        lines.insert(0, "columns = steady[S_ROWS * BLOCK : (S_ROWS + 1) * BLOCK].view(np.int64)")
    return lines


def _steady_books(models) -> list[str]:
    lines = []
    for i, model in enumerate(models):
        if model.steady_cut is not None:
            entry = [e.name for e in model.ledger].index(model.steady_cut)
            lines += [f"if mid == {i}:", f"    mdata[{i}][1][{entry}] += loss"]
    return lines or ["pass"]


def _steady_slots(models) -> list[str]:
    lines = []
    for i, model in enumerate(models):
        if model.steady_slot is not None:
            lines += [f"if mid == {i}:", f"    return {model.slots.index(model.steady_slot)}"]
    return lines + ["return -1"]


PARALLEL = {
    "@jit  # <parallel>": "@jit(parallel=True)",
    "@jit  # <parallel counts>": "@jit(allocates=True, parallel=True)",
    "@jit  # <calls parallel counts>": "@jit(allocates=True)",
}
"""Decorator lines of the template (the serial kernel compiles them as written, ``prange``
being ``range`` there) and what they become in the multi-threaded kernel. A ``prange`` loop
that sums counts over the grains allocates per-thread partial sums: that needs numba's NRT,
in the function and in its callers up to the entry point (checked with numba 0.68: a caller
without NRT fails to compile it). NRT's reference counting costs two atomic operations per
array argument per call, a few calls per step."""


GEOMETRY_ARGUMENTS = {2: "cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y", 3: "cs, k, ri, rj, dist, nc, n1, n2, t1, t2"}
"""The geometry arguments of the laws' force and energy functions by dimension (grainsim.contact)."""

CLAIM_ARGUMENTS = {2: "ai, aj", 3: "ui, uj"}
"""The template's names for the contact point on grains i and j that ``claim`` is asked about:
body-frame angles in 2D, body-frame unit vectors in 3D."""
BREAK_ARGUMENTS = {2: "bi, bj", 3: "ui, uj"}
"""The template's names for the broken contact's body-frame pointers that ``on_break`` gets."""


def _model_calls(source: str, models, touch: int, imports: list[str], dimensions: int) -> str:
    """``source`` with the imports and the init, force, energy, claim and on-break dispatch blocks of ``models``."""
    for i, model in enumerate(models):
        for role, spec in sorted(model.functions.items()):
            module, name = _target(spec)
            imports.append(f"from {module} import {name} as {role}_{i}")
    geometry = GEOMETRY_ARGUMENTS[dimensions]
    source = _replace_block(source, "imports", imports)
    source = _replace_block(
        source, "init", _dispatch(models, "init_{i}(mdata[{i}], cs, k, ri, rj, dist, tag)", False)
    )
    source = _replace_block(source, "force", _dispatch(models, "force_{i}(mdata[{i}], " + geometry + ")", True))
    source = _replace_block(
        source, "energy", _dispatch(models, "energy_{i}(mdata[{i}], " + geometry + ")", False)
    )
    claim = []
    for i, model in enumerate(models):
        if model.role == "claim":
            claim += [f"tag = claim_{i}(mdata[{i}], i, j, {CLAIM_ARGUMENTS[dimensions]})", "if tag != 0:",
                      f"    return np.int64({i}), tag"]
    source = _replace_block(source, "claim", claim + [f"return np.int64({touch}), NO_TAG"])
    return _replace_block(source, "on_break", _on_break(models, BREAK_ARGUMENTS[dimensions]))


def _on_break(models, pointers: str) -> list[str]:
    """The break listeners' calls, when the scene has both a model whose contacts leave a scar
    (``site_halfwidth``) and one that listens (``on_break``); else nothing."""
    leavers = [i for i, m in enumerate(models) if m.has("site_halfwidth")]
    listeners = [i for i, m in enumerate(models) if m.has("on_break")]
    if not (leavers and listeners):
        return ["pass"]
    lines = ["hw = 0.0"]
    for i in leavers:
        lines += [f"if mid == {i}:", f"    hw = site_halfwidth_{i}(mdata[{i}], cs, k, ri, rj)"]
    return lines + ["if hw > 0.0:"] + [f"    on_break_{i}(mdata[{i}], i, j, {pointers}, hw)" for i in listeners]


def kernel_source(models, touch: int, profile: bool = False, parallel: bool = False, dimensions: int = 2) -> str:
    """The kernel module specialised to ``models`` (ids are their positions);
    ``profile``: with phase clocks (see grainsim.kernel.clock); ``parallel``: the
    multi-threaded variant (see grainsim.kernel.template); ``dimensions`` 3: the
    3D kernel (grainsim.kernel.template3d, which has neither variant yet), with the
    steady pass when a model has a 3D ``steady_force``."""
    if dimensions == 3:
        if profile or parallel:
            raise ValueError("the 3D kernel has no profiling or multi-threaded variant yet")
        source = _model_calls(inspect.getsource(template3d), models, touch, [], 3)
        if not any(model.has("steady_force") for model in models):
            return source
        source = _replace_block(source, "steady_loops", _steady_loops3(models))
        source = _replace_block(source, "steady_slot", _steady_slots(models))
        return _replace_block(source, "contact_pass", ["contact_pass = contact_forces_steady"])
    source = inspect.getsource(template)
    if parallel:
        for mark, decorator in PARALLEL.items():
            source = source.replace(mark + "\n", decorator + "\n")
        source = _replace_block(source, "lane_work", ["cforce, lwork,"])
        source = _replace_block(source, "lane_zero", ["zero_forces(f, t)"])
        # A constant: numba's get_num_threads() would make the kernel uncacheable (a dynamic global).
        source = _replace_block(source, "grain_lanes", [f"return {numba.config.NUMBA_NUM_THREADS}"])
        source = _replace_block(source, "contact_pass", [
            "return contact_forces_lanes(",
            "    pos, rot, frc, trq, radius, ci, cj, cmodel, cptr, cstate, cpend, cgeom, csteady, gcont, gn, nli, nlj,",
            "    counts, clock, mdata, cforce, lwork,",
            ")",
        ])
    if profile:
        source = _replace_block(source, "tick", [
            "now = cycles()", "clock[phase] += now - clock[LAST]", "clock[LAST] = now",
        ])
        source = _replace_block(source, "count", ["clock[what] += n"])
        source = _replace_block(source, "stamp", ["return cycles()"])
        imports = ["from grainsim.kernel.clock import LAST, cycles"]
    else:
        imports = []
    source = _model_calls(source, models, touch, imports, 2)
    source = _replace_block(source, "steady_loops", _steady_loops(models))
    source = _replace_block(source, "lane_params", [f"params_{i} = mdata[{i}][0]" for i in range(len(models))])
    source = _replace_block(
        source, "lane_mdata", ["params = (" + "".join(f"(params_{i},), " for i in range(len(models))) + ")"]
    )
    return _replace_block(source, "steady_book", _steady_books(models))


def kernel_path(models, touch: int, profile: bool = False, parallel: bool = False, dimensions: int = 2) -> Path:
    """Where the kernel module for ``models`` lives (its name hashes its source)."""
    return _path_of(kernel_source(models, touch, profile, parallel, dimensions))


def _path_of(source: str) -> Path:
    return cache_dir() / f"grainsim_kernel_{hashlib.sha256(source.encode()).hexdigest()[:16]}.py"


def load_kernel(models, touch: int, profile: bool = False, parallel: bool = False, dimensions: int = 2):
    """The compiled-on-demand kernel module for ``models``, shared per process."""
    source = kernel_source(models, touch, profile, parallel, dimensions)
    path = _path_of(source)
    name = path.stem
    if name in _LOADED:
        return _LOADED[name]
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    _LOADED[name] = module
    return module
