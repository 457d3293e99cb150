"""A tests-only contact model whose 3D contacts leave scars: the 3D JKR contact in the bond role
with a ``site_halfwidth`` (asin(a0 / r_i), a0 the contact's JKR radius).

It stands in for the sintered neck (the model the rough contact's scars come from) so that the
3D kernel's break and claim paths can be tested on their own; it is not registered.
"""

import math

import attrs

from grainsim.jit import jit
from grainsim_jkr.law import A0
from grainsim_jkr.model import MODEL as JKR


@jit
def site_halfwidth(md, cs, k, ri, rj):
    """asin(a0 / ri): the scar a contact of JKR radius a0 would leave on a grain of radius ri."""
    return math.asin(min(1.0, cs[A0, k] / ri))


MODEL = attrs.evolve(
    JKR, name="scarring_jkr", role="bond",
    three_d=attrs.evolve(JKR.three_d, functions={
        **JKR.three_d.functions, "site_halfwidth": "grainsim_rough.tests.scarring:site_halfwidth",
    }),
)
