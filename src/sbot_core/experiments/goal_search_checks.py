"""The source's goal-search statements (its section 5.2), checked on a sweep's cells."""

import numpy as np

from sbot_core.experiments.cells import Cell, GOAL_SEARCH
from sbot_core.experiments.reproduction import (
    better, best_cells, CLOSE_TO_ONE, Check, cells_of, group_cells, marginal, p_label,
    success_text)


def goal_search_checks(cells: list[Cell]) -> list[Check]:
    """Every goal-search ordering of the source that the cells can decide."""
    groups = group_cells(cells, GOAL_SEARCH)
    best = {(c.prey_distance, c.strategy): c for c in best_cells(cells) if c.robots == 10}
    distances = sorted({d for d, _ in best})
    shared = [d for d in distances if all((d, s) in best for s in ('static', 'aligning',
                                                                   'moving'))]
    checks = []
    if shared:
        parts, holds = [], True
        for d in shared:
            m, a, s = best[(d, 'moving')], best[(d, 'aligning')], best[(d, 'static')]
            ok = not better(a, m) and not better(s, a)
            holds &= ok
            parts.append(f'{d:.2f} m: moving {success_text(m)}; aligning {success_text(a)}; '
                         f'static {success_text(s)}' + ('' if ok else ' (not in order)'))
        checks.append(Check(
            'moving > aligning > static in goal-search success at every prey distance (5.2)',
            'best cell of each strategy (success rate, then mean completion time), '
            '95 % Wilson interval in brackets', holds, '; '.join(parts)))
        parts, holds = [], True
        for d in shared:
            a, s = best[(d, 'aligning')], best[(d, 'static')]
            ok = (a.success_rate >= s.success_rate
                  and a.completion_time_mean < s.completion_time_mean)
            holds &= ok
            parts.append(f'{d:.2f} m: success {a.success_rate:.0f} vs {s.success_rate:.0f} %, '
                         f'completion {a.completion_time_mean:.0f} vs '
                         f'{s.completion_time_mean:.0f} s' + ('' if ok else ' (not so)'))
        checks.append(Check(
            'aligning outperforms static at every distance in both success rate and '
            'completion time (5.2)',
            'best cells: aligning success >= static and its mean completion time lower',
            holds, '; '.join(parts)))
    parts, holds = [], True
    for strategy in ('static', 'aligning', 'moving'):
        own = [best[(d, strategy)] for d in distances if (d, strategy) in best]
        rates = [c.success_rate for c in own]
        ok = all(x >= y for x, y in zip(rates, rates[1:]))
        holds &= ok
        parts.append(f'{strategy}: ' + ', '.join(f'{c.prey_distance:.2f} m {c.success_rate:.0f} %'
                                                 for c in own) + ('' if ok else ' (rises)'))
    checks.append(Check('success falls with prey distance (5.2)',
                        "each strategy's best-cell success rate never rises with the distance",
                        holds, '; '.join(parts)))
    near = [best[(d, 'moving')] for d in (1.80, 2.25, 2.70) if (d, 'moving') in best]
    if near:
        checks.append(Check(
            'the moving strategy still succeeds close to always at 2.25 and 2.70 m (5.2)',
            f'best moving cell at 1.80, 2.25 and 2.70 m: success >= {CLOSE_TO_ONE:.0f} %',
            all(c.success_rate >= CLOSE_TO_ONE for c in near),
            '; '.join(f'{c.prey_distance:.2f} m {success_text(c)}' for c in near)))
    far = [best[(d, 'moving')] for d in distances if d > 2.70 and (d, 'moving') in best]
    if far:
        checks.append(Check(
            'the moving strategy goes on finding the prey at 3.15-4.05 m (5.2)',
            'best moving cell at each of those distances: success > 0',
            all(c.success_rate > 0 for c in far),
            '; '.join(f'{c.prey_distance:.2f} m {success_text(c)}' for c in far)))
    parts, holds = [], True
    for strategy, high_helps in (('static', True), ('aligning', True), ('moving', False)):
        for d in distances:
            members = cells_of(groups, 10, d, strategy)
            if not members:
                continue
            line = marginal(members, 'success_rate', 'p_chain_to_expl')
            lows = [line[p] for p in (0.001, 0.005) if p in line]
            highs = [line[p] for p in (0.1, 1.0) if p in line]
            if not lows or not highs:
                continue
            low, high = np.mean(lows), np.mean(highs)
            ok = high > low if high_helps else low > high
            holds &= ok
            parts.append(f'{strategy} {d:.2f} m: {low:.0f} vs {high:.0f} %'
                         + ('' if ok else ' (not so)'))
    checks.append(Check(
        'a high P_chain→expl helps static and aligning, a low one helps moving (5.2)',
        'success rate averaged over P_expl→chain, at P_chain→expl 0.001 and 0.005 (low) vs '
        '0.1 and 1.0 (high): low vs high', holds, '; '.join(parts)))
    static = [best[(d, 'static')] for d in distances if (d, 'static') in best]
    if len(static) > 1:
        values = [c.p_expl_to_chain for c in static]
        checks.append(Check(
            "static: the best P_expl→chain falls as the prey moves farther (5.2)",
            "the best static cell's P_expl→chain never rises with the distance",
            all(x >= y for x, y in zip(values, values[1:])),
            ', '.join(f'{c.prey_distance:.2f} m: {p_label(c.p_expl_to_chain)}' for c in static)))
    moving = [best[(d, 'moving')] for d in distances if d >= 2.70 and (d, 'moving') in best]
    if moving:
        checks.append(Check(
            'moving: only P_expl→chain 0.005 and 0.01 succeed at the larger distances (5.2)',
            "the best moving cell's P_expl→chain at 2.70 m and beyond is 0.005 or 0.01",
            all(c.p_expl_to_chain in (0.005, 0.01) for c in moving),
            ', '.join(f'{c.prey_distance:.2f} m: {p_label(c.p_expl_to_chain)} / '
                      f'{p_label(c.p_chain_to_expl)}' for c in moving)))
    return checks
