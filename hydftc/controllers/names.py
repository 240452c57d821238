"""The names of the built-in controllers, in one place (registry names, the paper's row order).

Every module that spells a built-in controller's name imports it from here: the paper's three
(Section V.B), the candidate beyond the paper, and the one whose internals the paper shows.
"""

from __future__ import annotations

PROPOSED = "proposed"  # the paper's active FTC: s from the fault detector (26)
BC2 = "bc2"  # backstepping with two disturbance observers, no identification (s = 0)
BCA = "bca"  # backstepping with always-on leakage identification (s = 1)
COMPOSITE = "composite"  # beyond the paper: the matched observer kept on the residual
#: beyond the paper: BC2 with its own isolating diagnoser, accommodating what it isolates
DIAGNOSE_ACCOMMODATE = "diagnose_accommodate"

#: The paper's controllers, in the row order of its Tables 3-6 (registry names).
PAPER_CONTROLLERS = (PROPOSED, BC2, BCA)
#: The candidate beyond the paper that `hydftc.analysis.targets` checks against the three.
CANDIDATE = COMPOSITE
#: The built-in variants of the backstepping law, in registration order.
BUILTIN_CONTROLLERS = (*PAPER_CONTROLLERS, COMPOSITE)
#: Built-in controllers beyond the variants: name -> "module:factory".
ACCOMMODATING_CONTROLLERS = {
    DIAGNOSE_ACCOMMODATE: "hydftc.controllers.accommodation:diagnose_accommodate",
}
