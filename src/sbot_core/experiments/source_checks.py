"""Every statement of the source's results sections, checked on a sweep's cells."""

from sbot_core.experiments.cells import CHAIN_FORMATION, Cell, GOAL_SEARCH
from sbot_core.experiments.chain_formation_checks import chain_formation_checks
from sbot_core.experiments.goal_search_checks import goal_search_checks
from sbot_core.experiments.reproduction import Check, orphan_check


def checks(cells: list[Cell]) -> list[Check]:
    """Every ordering the source states, on the cells at hand."""
    out = []
    if any(c.experiment == GOAL_SEARCH for c in cells):
        out += goal_search_checks(cells)
    if any(c.experiment == CHAIN_FORMATION for c in cells):
        out += chain_formation_checks(cells)
    orphan = orphan_check(cells)
    if orphan is not None:
        out.append(orphan)
    # a statement with no figures (a strategy or robot count not in the cells yet) is not
    # checked, rather than held vacuously
    return [c for c in out if c.evidence]
