"""The contact-model interface: what a plugin hands to the kernel.

A contact model is plain data (:class:`ContactModel`) naming

* an attrs parameter class, validated when a config is loaded;
* the per-contact state slots it owns (floats, one row of the state table per slot);
* its ledger entries (energies it dissipates, events it counts) and elastic modes;
* a module of ``@numba.njit`` functions with the fixed signatures below.

The kernel is generated once per combination of models (see
:mod:`grainsim.kernel.codegen`) and calls these functions directly, so a model
costs the same as inline code, and a scene that does not name a model compiles
none of its code.

Signatures of the jitted functions (``md`` is the model's data tuple,
``(params, ledger, elastic, *extra)``, built by :meth:`ContactModel.pack`;
``cs`` the contact-state table, slot-major: ``cs[SLOT, k]`` is slot SLOT of
contact k; ``ri, rj`` the grain radii,
``dist`` the centre distance, ``nc`` the unit vector from grain j to grain i,
``n1``/``n2`` the world-frame contact pointers of grains i and j)::

    init(md, cs, k, ri, rj, dist, tag)                     -> None
        fill cs[:, k] for a new contact; book any formation energy in md[1]
    force(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
        -> (fn, ft, m1, m2, dth1, dth2, broken)
        fn: force on grain i along nc (> 0 repulsive), ft along t = z x nc;
        m1, m2: torques on i and j; dth1, dth2: rotations to apply to the
        pointers (spring cuts); broken: 1 if the contact is gone, with its
        stored energy already booked in md[1]
    energy(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y) -> None
        add the stored elastic energy of contact k, by mode, into md[2]

Rules the kernel relies on:

* decorate the functions with :func:`grainsim.jit.jit` (numba ``njit`` with
  ``cache=True, error_model="numpy"``);
* ``cs[:, k]`` is zeroed before ``init``; the table has as many slots as the
  widest model in the scene; contacts are renumbered when one is removed
  (keep no contact numbers);
* ``energy`` adds into its buffer, never assigns;
* forces and torques are the exact derivatives of what ``energy`` reports, and
  every energy that leaves the stored springs (a cut, a break, a formation)
  is booked in ``md[1]`` so the books close;
* never change a contact's model inside ``force``: a broken contact returns
  ``broken = 1`` and the transition rule decides what forms next.

Optional, and worth it for speed: the common case of ``force`` alone::

    steady_force(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
        -> (fn, ft, m1, m2, handled, value)
        what ``force`` returns for a contact that neither breaks nor has a
        spring cut this step, with handled = True; handled = False when it
        cannot tell, and the kernel calls ``force`` for that contact.
        ``value`` is the new value of the model's ``steady_slot`` (the kernel
        stores it when handled). A model that names a ``steady_cut`` ledger
        entry may cut a spring there too and returns
        ``(fn, ft, m1, m2, handled, value, cut, n1x, n1y, n2x, n2y, loss)``:
        whether it cut, the world-frame pointers after the cut (the
        kernel stores them when cut) and the energy the cut dissipated (the
        kernel books it into that entry). It must not write ``cs`` or ``md``, read
        of ``md`` only its parameters ``md[0]`` (the multi-threaded kernel hands it
        ``(md[0],)``: a numba parallel loop cannot take tuples of arrays), branch
        only where LLVM can turn the branch into a select, loop and call
        nothing: the kernel evaluates it for every contact in a loop that
        LLVM vectorises (4 or 8 contacts per instruction). Without it every
        contact takes ``force``, which is correct and about 1.3x slower.

    steady_plain(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y)
        a model with a ``steady_cut`` may name this too: ``steady_force``
        with the same results, bit for bit, for every contact it handles,
        declining those that need the cut. The kernel then runs it on every
        contact and ``steady_force`` on the declined ones only
        (:func:`grainsim.kernel.template.steady_forces`). A choice that
        replaces ``steady_force`` and not ``steady_plain`` drops it.

    steady_cut_due(md, cs, k, ri, rj, dist, ncx, ncy, n1x, n1y, n2x, n2y) -> bool
        a model with a ``steady_plain`` may name this too: whether the contact
        is due the cut ``steady_plain`` declines it for, a cheap test under the
        rules of ``steady_force``. The kernel counts it over a block of contacts
        and, when many are due (``grainsim.kernel.template.ROLLING``), runs
        ``steady_force`` alone over the block. A guide to speed only: the
        numbers are the same whichever path a block takes.

In 3D (``dimensions: 3``, :mod:`grainsim.kernel.template3d`) a model names other
functions, in :attr:`ContactModel.three_d` (a :class:`Law3D`); vectors are 3-tuples
``(x, y, z)`` of floats, ``nc`` from grain j to grain i, ``n1, n2`` the world-frame
contact pointers and ``t1, t2`` the world-frame twisting pointers (unit vectors
perpendicular to nc at formation, equal there, rotating with grains i and j)::

    init(md, cs, k, ri, rj, dist, tag)                     -> None (as in 2D)
    force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2)
        -> (f, m1, m2, cut, n1, n2, t1, t2, broken)
        f: force on grain i (grain j gets -f); m1, m2: torques on i and j;
        cut: 1 if a spring was cut, with the pointers after the cut
        (the kernel stores them); broken as in 2D
    energy(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2)    -> None (as in 2D)

The same rules hold; the stored energy must not change under a common rotation
of everything (then the torques and forces conserve angular momentum).
Optional, and worth it for speed, as in 2D::

    steady_force(md, cs, k, ri, rj, dist, nc, n1, n2, t1, t2)
        -> (f, m1, m2, handled, value)
        what ``force`` returns for a contact that neither breaks nor has a
        spring cut this step (f, m1, m2 to 1e-12 of their scale: a law may
        solve its root with a fixed number of steps, or take a cheaper but
        equally exact form of a function there), with handled = True;
        handled = False when it cannot tell, and the kernel calls ``force``.
        ``value``: the new value of :attr:`Law3D.steady_slot`. The 2D rules of
        ``steady_force`` hold (no write to ``cs`` or ``md``, no loop, call or
        branch LLVM cannot make a select: no libm call such as atan2, which
        LLVM cannot vectorise); a 3D steady law makes no spring cut (no
        ``steady_cut`` or ``steady_plain`` in 3D). Without it every contact
        takes ``force`` as before, in the same order, with the same numbers.
The optional functions below keep their 2D names and roles in 3D, with the
angles replaced by body-frame unit vectors (a scar on a sphere is a spherical
cap: a centre direction and an angular half-width)::

    site_halfwidth(md, cs, k, ri, rj) -> float             (as in 2D)
    claim(md, i, j, ui, uj) -> tag
        ui, uj: the body-frame unit vectors of the new contact point on grains
        i and j (-nc in i's frame, +nc in j's: the new contact's pointers)
    on_break(md, i, j, ui, uj, halfwidth) -> None
        ui, uj: the broken contact's body-frame pointers n1 (on i), n2 (on j),
        the centres of the caps it leaves

A choice between laws that the kernel should compile rather than test at
every call (so that the default costs nothing) is made by
``compiled_functions``: it names, for given parameters, the functions that
replace some of ``functions`` (see :func:`kernel_models`).

Optional, for models whose contacts leave a mark when they break::

    site_halfwidth(md, cs, k, ri, rj) -> float   angular half-width of the scar

and for models that claim new contacts or listen to breaks (the rough neck)::

    claim(md, i, j, a_i, a_j) -> tag   (0: no claim) with a_i, a_j the body-frame
        angles of the contact point on grains i and j
    on_break(md, i, j, a_i, a_j, halfwidth) -> None
"""

from __future__ import annotations

from typing import Any, Callable

import attrs
import numpy as np

ROLES = ("touch", "bond", "claim")
"""How a model enters a scene.

``touch``: contacts made when grains touch during a run (exactly one per scene);
``bond``: the model given to the initial contacts of a sintered scene;
``claim``: a model that may claim a new contact before the touch model does.
"""

LEDGER_KINDS = ("energy", "count")


@attrs.frozen
class LedgerEntry:
    """One accumulator a model writes: an energy channel (J) or an event count."""

    name: str
    kind: str = attrs.field(default="energy", validator=attrs.validators.in_(LEDGER_KINDS))
    doc: str = ""


@attrs.frozen
class Law3D:
    """What a contact model brings to a 3D scene (see the module docstring, "In 3D")."""

    functions: dict[str, str]
    """Role -> ``"module:function"`` for init, force, energy of the 3D law."""
    slots: tuple[str, ...]
    """The per-contact state slots of the 3D law (in place of the 2D ones)."""
    ledger: tuple[LedgerEntry, ...] = ()
    """Ledger entries the 3D law has beyond the 2D ones (after them, or after the first
    :attr:`ledger_after` of them)."""
    ledger_after: int | None = None
    """How many of the 2D ledger entries come before :attr:`ledger` in 3D (None: all of them).
    A model whose 2D ledger extends another model's and whose 3D law calls that model's 3D
    functions puts the 3D entries where those functions write them (the rough contact's
    ``twisting_friction`` after the JKR entries, before its own site counts)."""
    elastic_modes: tuple[str, ...] = ()
    """Elastic modes beyond the 2D ones (after them)."""
    periods: Callable[..., dict[str, float]] | None = None
    """Spring periods beyond the 2D ones (same signature as :attr:`ContactModel.periods`)."""
    unsupported: Callable[..., list[str]] | None = None
    """``unsupported(params) -> ["key: why", ...]``: parameter choices the 3D law does not have
    yet (a 3D scene with them is refused at load time)."""
    compiled_functions: Callable[..., dict[str, str]] | None = None
    """As :attr:`ContactModel.compiled_functions`, naming 3D functions (the neck's ``shear_lever``)."""
    compiled_slots: Callable[..., tuple[str, ...]] | None = None
    """As :attr:`ContactModel.compiled_slots`, after :attr:`slots` (JKR's ``snap_in: dissipated`` offset)."""
    steady_slot: str | None = None
    """The slot whose new value the 3D ``steady_force`` returns (None: it changes none; see the
    module docstring, "In 3D")."""

    def __attrs_post_init__(self):
        missing = {"init", "force", "energy"} - set(self.functions)
        if missing:
            raise ValueError(f"3D law lacks the functions {sorted(missing)}")
        if self.steady_slot is not None and self.steady_slot not in self.slots:
            raise ValueError(f"3D law: steady_slot {self.steady_slot!r} is not one of its slots")


@attrs.frozen
class ContactModel:
    """Registration record of a contact model (see the module docstring)."""

    name: str
    params: type
    """attrs class of the parameters; every field has a default and a docstring."""
    functions: dict[str, str]
    """Role -> ``"module:function"`` for init, force, energy (and optional ones)."""
    slots: tuple[str, ...]
    """Names of the per-contact state slots, in column order."""
    ledger: tuple[LedgerEntry, ...]
    elastic_modes: tuple[str, ...]
    role: str = attrs.field(validator=attrs.validators.in_(ROLES))
    pack: Callable[..., tuple[np.ndarray, tuple]]
    """``pack(params, material, scene) -> (float64 params vector, extra arrays)``."""
    periods: Callable[..., dict[str, float]]
    """``periods(params, material, radius, mass, inertia) -> {spring name: oscillation period (s)}``
    for grains of that radius (the original R), mass and moment of inertia (kg m^2)."""
    rest_distance: Callable[..., float]
    """``rest_distance(params, material, ri, rj) -> centre distance where the contact is at rest``."""
    constants: Callable[..., dict[str, float]] | None = None
    """``constants(params, material, radius) -> {name: value}`` for ``grainsim constants``."""
    steady_slot: str | None = None
    """The slot whose new value ``steady_force`` returns (None: it changes none)."""
    steady_cut: str | None = None
    """The ledger entry of the spring cuts ``steady_force`` makes itself (None: it makes none;
    see the module docstring for what it returns then)."""
    check_extras: Callable[..., list[str]] | None = None
    """``check_extras(params, extras) -> [problem, ...]`` for extra arrays read back from a
    checkpoint (shapes and types are checked already): the values the jitted code relies on,
    such as counts that index other arrays. Required of a model with integer extra arrays:
    the kernel does not check bounds, so a checkpoint of such a model is refused without it."""
    energy_bounds: Callable[..., tuple[float, float]] | None = None
    """``energy_bounds(params, material, radius) -> (break_energy, formation_energy)``, both in J,
    for grains of ``radius``: the least energy above its ground state (the zero of ``energy``)
    that a contact of this model must hold to break, and the most it holds above that
    ground state when it forms. The outcome observer's proof that a fragment cannot come
    apart (docs/physics.md, "Stop rule") rests on them; a model without them is never
    proven unbreakable, so runs with its contacts go to ``run.max_time``."""
    compiled_functions: Callable[..., dict[str, str]] | None = None
    """``compiled_functions(params, models, touch) -> {role: "module:function"}``: the jitted
    functions that replace some of ``functions`` for these parameters, for a choice compiled
    into the kernel instead of read at run time, so that the default choice costs nothing
    (the JKR law's ``snap_in``). ``models`` and ``touch`` are the scene's (record, params)
    list and touch-model id, for a model that inherits the choice from another (the rough
    contact from the scene's JKR touch model)."""
    compiled_slots: Callable[..., tuple[str, ...]] | None = None
    """``compiled_slots(params, models, touch) -> (slot, ...)``: the slots the compiled functions
    need after ``slots`` (the JKR law's normal damping), so that a scene without that choice
    carries none of them."""
    time_step_param: int | None = None
    """Index in the parameter vector ``pack`` returns where the simulation writes the time step (s),
    for laws that read it (the JKR normal damping's finite difference); None: no law does."""
    three_d: Law3D | None = None
    """The model's 3D law; None: the model exists in 2D only, a 3D scene naming it is refused."""
    doc: str = ""

    def __attrs_post_init__(self):
        missing = {"init", "force", "energy"} - set(self.functions)
        if missing:
            raise ValueError(f"contact model {self.name!r} lacks the functions {sorted(missing)}")
        if self.role == "claim" and not {"claim", "on_break"} <= set(self.functions):
            raise ValueError(f"contact model {self.name!r} has role 'claim' but no claim/on_break functions")
        if self.steady_slot is not None and self.steady_slot not in self.slots:
            raise ValueError(f"contact model {self.name!r}: steady_slot {self.steady_slot!r} is not one of its slots")
        if self.steady_cut is not None and self.steady_cut not in [e.name for e in self.ledger]:
            raise ValueError(f"contact model {self.name!r}: steady_cut {self.steady_cut!r} is not one of its ledger entries")

    def has(self, function: str) -> bool:
        """Whether the model provides the optional jitted ``function``."""
        return function in self.functions

    @property
    def dimensions(self) -> tuple[int, ...]:
        """The scene dimensions this model has laws for."""
        return (2, 3) if self.three_d is not None else (2,)

    def in_dimensions(self, dimensions: int) -> "ContactModel":
        """The record a scene of ``dimensions`` uses: itself in 2D; in 3D the record with the
        3D law's functions, slots, ledger, modes, periods, compiled choices and steady slot, and
        without the 2D kernel's steady cuts. ValueError when the model has no 3D law."""
        if dimensions == 2 or (self.three_d is not None and self.functions == self.three_d.functions):
            return self
        if self.three_d is None:
            raise ValueError(f"contact model {self.name!r} has no 3D law (dimensions: {list(self.dimensions)})")
        law = self.three_d
        at = len(self.ledger) if law.ledger_after is None else law.ledger_after
        periods = self.periods
        if law.periods is not None:
            def periods(params, material, radius, mass, inertia, _two=self.periods, _three=law.periods):
                return {**_two(params, material, radius, mass, inertia), **_three(params, material, radius, mass, inertia)}
        return attrs.evolve(
            self, functions=dict(law.functions), slots=law.slots, ledger=self.ledger[:at] + law.ledger + self.ledger[at:],
            elastic_modes=self.elastic_modes + law.elastic_modes, periods=periods, steady_slot=law.steady_slot,
            steady_cut=None, compiled_functions=law.compiled_functions, compiled_slots=law.compiled_slots,
            time_step_param=None,
        )

    def default_params(self) -> Any:
        """The parameter object with every default filled in."""
        return self.params()

    def compiled_for(self, params, models, touch: int) -> "ContactModel":
        """This record with the jitted functions and slots ``params`` compile (see ``compiled_functions``
        and ``compiled_slots``)."""
        chosen = self.compiled_functions(params, models, touch) if self.compiled_functions else {}
        slots = self.compiled_slots(params, models, touch) if self.compiled_slots else ()
        if not (chosen or slots):
            return self
        functions = {**self.functions, **chosen}
        if "steady_force" in chosen and "steady_plain" not in chosen:
            # The default's common path would not be the chosen law's.
            functions.pop("steady_plain", None)
        if "force" in chosen and "steady_force" not in chosen:
            # Nor would its steady path (a 3D choice of force and energy only): every contact takes force.
            functions.pop("steady_force", None)
            functions.pop("steady_plain", None)
        return attrs.evolve(self, functions=functions, slots=self.slots + tuple(slots))


def kernel_models(models, touch: int) -> list[ContactModel]:
    """The records whose functions a scene's kernel compiles, from its (record, params) pairs."""
    return [model.compiled_for(params, models, touch) for model, params in models]
