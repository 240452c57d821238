"""The names of the built-in controllers, in one place (registry names, the paper's row order).

Every module that spells a built-in controller's name imports it from here: the paper's three
(Section V.B), the candidate beyond the paper, and the one whose internals the paper shows.
"""

from __future__ import annotations

PROPOSED = "proposed"  # the paper's active FTC: s from the fault detector (26)
BC2 = "bc2"  # backstepping with two disturbance observers, no identification (s = 0)
BCA = "bca"  # backstepping with always-on leakage identification (s = 1)
COMPOSITE = "composite"  # beyond the paper: the matched observer kept on the residual

#: The paper's controllers, in the row order of its Tables 3-6 (registry names).
PAPER_CONTROLLERS = (PROPOSED, BC2, BCA)
#: The candidate beyond the paper that `hydftc.analysis.targets` checks against the three.
CANDIDATE = COMPOSITE
#: Every built-in controller, in registration order.
BUILTIN_CONTROLLERS = (*PAPER_CONTROLLERS, COMPOSITE)
