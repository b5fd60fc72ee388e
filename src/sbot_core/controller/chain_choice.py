"""Which chain-member an explorer follows (source 3.4.3.1, Figure 3.7).

Of the two closest perceived chain-members (the nest included), the one whose colour follows
the other's in NEST -> BLUE -> GREEN -> RED -> BLUE ... leads away from the nest: a
forward-explorer takes it, a backward-explorer takes the other. Equal colours: the closer one.
"""

from sbot_core import colours
from sbot_core.controller.perception import PerceivedObject


def leads_away(a: PerceivedObject, b: PerceivedObject) -> tuple[PerceivedObject, PerceivedObject]:
    """(away, towards): which of two members of different colours leads away from the nest.

    Among BLUE, GREEN, RED one colour is always the other's successor. The nest is the root,
    so a chain colour next to it leads away even when it is not BLUE (GREEN or RED there means
    the chain between them is hidden; the non-nest member still is the farther one).
    """
    if colours.is_successor(a.colour, b.colour):
        return b, a
    if colours.is_successor(b.colour, a.colour):
        return a, b
    if a.colour == colours.NEST:
        return b, a
    if b.colour == colours.NEST:
        return a, b
    raise ValueError(f'colours {a.colour} and {b.colour} are not two member colours')


def choose_member(members: list[PerceivedObject], forward: bool) -> PerceivedObject | None:
    """Figure 3.7: the member a forward (or backward) explorer refers its behaviours to.

    `members` are perceived objects of member colours; None when there are none. Ties in
    distance keep the members' order (scan order), so the choice is deterministic.
    """
    if not members:
        return None
    if len(members) == 1:
        return members[0]
    first, second = sorted(members, key=lambda o: o.distance)[:2]   # stable sort
    if first.colour == second.colour:
        return first
    away, towards = leads_away(first, second)
    return away if forward else towards
