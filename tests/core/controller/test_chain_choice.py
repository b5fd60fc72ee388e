"""Figure 3.7: which of the two closest chain-members an explorer follows."""

import pytest

from sbot_core import colours as C
from sbot_core.controller.chain_choice import choose_member
from sbot_core.controller.perception import PerceivedObject

N, B, G, R = C.NEST, C.BLUE, C.GREEN, C.RED

#: (closer colour, farther colour) -> colour of the member that leads away from the nest.
#: Equal colours: the closer one (marked 'closer').
AWAY = {
    (N, N): 'closer', (N, B): B, (N, G): G, (N, R): R,
    (B, N): B, (B, B): 'closer', (B, G): G, (B, R): B,
    (G, N): G, (G, B): G, (G, G): 'closer', (G, R): R,
    (R, N): R, (R, B): B, (R, G): R, (R, R): 'closer',
}


def obj(colour: int, distance: float, bearing: float = 0.0) -> PerceivedObject:
    return PerceivedObject(colour, distance, bearing, 5)


@pytest.mark.parametrize('pair', sorted(AWAY))
@pytest.mark.parametrize('forward', [True, False])
def test_all_colour_pairs(pair, forward):
    near, far = obj(pair[0], 0.2, 1.0), obj(pair[1], 0.3, -1.0)
    for members in ([near, far], [far, near]):          # order of perception is irrelevant
        chosen = choose_member(members, forward)
        if AWAY[pair] == 'closer':
            assert chosen is near
        else:
            away = near if near.colour == AWAY[pair] else far
            towards = far if away is near else near
            assert chosen is (away if forward else towards)


def test_only_the_two_closest_count():
    # The nearest two are BLUE and GREEN; the RED one far away plays no part.
    members = [obj(R, 0.45), obj(B, 0.2), obj(G, 0.25), obj(N, 0.4)]
    assert choose_member(members, True).colour == G
    assert choose_member(members, False).colour == B


def test_single_and_no_member():
    assert choose_member([], True) is None
    only = obj(G, 0.3)
    assert choose_member([only], True) is only
    assert choose_member([only], False) is only


def test_equal_distances_keep_perception_order():
    a, b = obj(B, 0.3, 1.0), obj(B, 0.3, 2.0)
    assert choose_member([a, b], True) is a
    assert choose_member([b, a], False) is b
