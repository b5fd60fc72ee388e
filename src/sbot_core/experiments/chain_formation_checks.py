"""The source's chain-formation statements (its sections 4.2.2 and 4.2.3), checked on a
sweep's cells."""

import math
from typing import Iterator

from sbot_core.experiments.cells import CHAIN_FORMATION, Cell, strategy_rank
from sbot_core.experiments.reproduction import (
    AXES, Check, GRID, LINEAR_GROWTH, R_NEST, cell_at, cells_of, grid_mean, group_cells,
    marginal, p_label)


def _grids(groups: dict[tuple, list[Cell]], robot_counts: list[int], strategies: list[str]
           ) -> Iterator[tuple[int, str, list[Cell]]]:
    """(robots, strategy, cells) of every chain-formation grid there are cells of."""
    for n in robot_counts:
        for s in strategies:
            members = cells_of(groups, n, 0.0, s)
            if members:
                yield n, s, members


def chain_formation_checks(cells: list[Cell]) -> list[Check]:
    """Every chain-formation ordering of the source that the cells can decide."""
    groups = group_cells(cells, CHAIN_FORMATION)
    robot_counts = sorted({key[0] for key in groups})
    strategies = sorted({key[2] for key in groups}, key=strategy_rank)
    checks = []

    parts, holds = [], True
    for n in robot_counts:
        for s in strategies:
            line = marginal(cells_of(groups, n, 0.0, s), 'chains_mean', 'p_expl_to_chain')
            if len(line) < 2:
                continue
            ok = line[max(line)] > line[min(line)]
            holds &= ok
            parts.append(f'{s} {n}: {line[min(line)]:.2f} → {line[max(line)]:.2f}'
                         + ('' if ok else ' (not so)'))
    checks.append(Check(
        'a high P_expl→chain forms more chains (4.2.2)',
        'chains averaged over P_chain→expl, at P_expl→chain 0.001 → 1.0', holds,
        '; '.join(parts)))

    parts, holds = [], True
    for n, s, members in _grids(groups, robot_counts, strategies):
        spread = {}
        for pe in (min(GRID), max(GRID)):
            row = [c.chains_mean for c in members if c.p_expl_to_chain == pe]
            spread[pe] = (max(row) - min(row)) if row else math.nan
        if any(math.isnan(v) for v in spread.values()):
            continue
        ok = bool(spread[max(GRID)] > spread[min(GRID)])
        holds &= ok
        parts.append(f'{s} {n}: {spread[min(GRID)]:.2f} vs {spread[max(GRID)]:.2f}'
                     + ('' if ok else ' (not so)'))
    checks.append(Check(
        'P_chain→expl changes the number of chains only when P_expl→chain is high (4.2.2)',
        'range of the cell means of chains over P_chain→expl, at P_expl→chain 0.001 vs 1.0',
        holds, '; '.join(parts)))

    parts, holds = [], True
    for n in robot_counts:
        means = {s: grid_mean(cells_of(groups, n, 0.0, s), 'chains_mean') for s in strategies}
        if 'moving' in means:
            ok = all(means['moving'] < v for s, v in means.items() if s != 'moving')
            holds &= ok
            parts.append(f'{n} robots: ' + ', '.join(f'{s} {v:.2f}' for s, v in means.items())
                         + ('' if ok else ' (not so)'))
    checks.append(Check('the moving strategy forms fewer chains than the other two (4.2.2)',
                        'chains averaged over the whole grid', holds, '; '.join(parts)))

    parts, holds = [], True
    low = (lambda c: c.p_expl_to_chain <= 0.01 and c.p_chain_to_expl <= 0.01)
    for n in robot_counts:
        stds = {s: grid_mean(cells_of(groups, n, 0.0, s), 'chains_std', low) for s in strategies}
        means = {s: grid_mean(cells_of(groups, n, 0.0, s), 'chains_mean', low) for s in strategies}
        if 'moving' in stds:
            ok = all(stds['moving'] <= v for s, v in stds.items() if s != 'moving')
            holds &= ok
            parts.append(f'{n} robots: std ' + ', '.join(f'{s} {v:.2f}' for s, v in stds.items())
                         + f'; moving mean {means["moving"]:.2f} chains'
                         + ('' if ok else ' (not so)'))
    checks.append(Check(
        'moving with low values of both probabilities: nearly always one chain, a very low '
        'standard deviation (4.2.2)',
        'cells with both probabilities <= 0.01: mean of the chains standard deviation, '
        "moving's the lowest", holds, '; '.join(parts)))

    if len(robot_counts) > 1:
        small, large = robot_counts[0], robot_counts[-1]
        parts, holds = [], True
        for s in strategies:
            a = grid_mean(cells_of(groups, small, 0.0, s), 'chains_mean')
            b = grid_mean(cells_of(groups, large, 0.0, s), 'chains_mean')
            if not a > 0 or math.isnan(b):
                continue
            top = max(c.chains_mean for c in cells_of(groups, large, 0.0, s))
            ok = b / a < 1.5 and top <= 4.0
            holds &= ok
            parts.append(f'{s}: {a:.2f} → {b:.2f} (x{b / a:.2f}), largest cell {top:.1f}'
                         + ('' if ok else ' (not so)'))
        checks.append(Check(
            'the number of chains does not scale with the group size; about three chains '
            'suffice to prevent new ones (4.2.2)',
            f'grid-mean chains from {small} to {large} robots grow by less than x1.5 (the '
            f'robots x{large / small:g}), and no {large}-robot cell averages more than 4',
            holds, '; '.join(parts)))

    parts, holds, counts = [], True, []
    for n in robot_counts:
        base = cells_of(groups, n, 0.0, 'static')
        for s in ('aligning', 'moving'):
            members = cells_of(groups, n, 0.0, s)
            if not base or not members:
                continue
            wins = total = 0
            for cell in members:
                other = cell_at(base, cell.p_expl_to_chain, cell.p_chain_to_expl)
                if other is not None:
                    total += 1
                    wins += cell.max_distance_mean > other.max_distance_mean
            counts.append((wins, total))
            parts.append(f'{s} {n} robots: {wins} of {total} cells, grid mean '
                         f'{grid_mean(members, "max_distance_mean"):.2f} vs '
                         f'{grid_mean(base, "max_distance_mean"):.2f} m')
    holds = bool(counts) and all(w == t for w, t in counts)
    checks.append(Check(
        'aligning and moving reach farther than static for every pair of probabilities (4.2.3)',
        'mean reach (max_distance) of each cell against the static cell of the same '
        'probabilities', holds, '; '.join(parts)))

    parts, holds = [], True
    for n, s, members in _grids(groups, robot_counts, strategies):
        for axis, name in zip(AXES, ('P_expl→chain', 'P_chain→expl')):
            line = marginal(members, 'max_distance_mean', axis)
            if len(line) < 2:
                continue
            ok = line[min(line)] > line[max(line)]
            holds &= ok
            if not ok:
                parts.append(f'{s} {n} robots along {name}: {line[min(line)]:.2f} vs '
                             f'{line[max(line)]:.2f} m')
        both = cell_at(members, min(GRID), min(GRID))
        most = max(members, key=lambda c: c.max_distance_mean)
        parts.append(f'{s} {n}: farthest at {p_label(most.p_expl_to_chain)} / '
                     f'{p_label(most.p_chain_to_expl)} ({most.max_distance_mean:.2f} m)'
                     + (f', at 0.001 / 0.001 {both.max_distance_mean:.2f} m' if both
                        else ''))
    checks.append(Check(
        'chains reach farther for smaller values of both probabilities (4.2.3)',
        'reach averaged over the other probability, at 0.001 vs 1.0, along each axis',
        holds, '; '.join(parts)))

    if len(robot_counts) > 1:
        small, large = robot_counts[0], robot_counts[-1]
        parts, holds = [], True
        for s in strategies:
            a = grid_mean(cells_of(groups, small, 0.0, s), 'max_distance_mean') - R_NEST
            b = grid_mean(cells_of(groups, large, 0.0, s), 'max_distance_mean') - R_NEST
            if not a > 0 or math.isnan(b):
                continue
            ok = LINEAR_GROWTH[0] <= b / a <= LINEAR_GROWTH[1]
            holds &= ok
            parts.append(f'{s}: {a:.2f} → {b:.2f} m (x{b / a:.2f})'
                         + ('' if ok else ' (not so)'))
        checks.append(Check(
            'reach grows about linearly with the robot count (4.2.3)',
            f'grid-mean chain length (reach - r_nest) from {small} to {large} robots grows by a '
            f'factor in [{LINEAR_GROWTH[0]:g}, {LINEAR_GROWTH[1]:g}] (x{large / small:g} exactly '
            'proportional)', holds, '; '.join(parts)))

    parts, counts_by = [], {}
    for n in robot_counts:
        top = max((c.max_distance_mean for s in strategies for c in cells_of(groups, n, 0.0, s)),
                  default=math.nan)
        if math.isnan(top):
            continue
        wide = {s: sum(1 for c in cells_of(groups, n, 0.0, s) if c.max_distance_mean >= 0.8 * top)
                for s in strategies}
        counts_by[n] = wide
        parts.append(f'{n} robots (best {top:.2f} m): '
                     + ', '.join(f'{s} {v}' for s, v in wide.items()))
    holds = bool(counts_by) and all(w.get('moving', 0) > w.get('static', 0)
                                    for w in counts_by.values())
    checks.append(Check(
        'moving reaches high distances over a wider range of probabilities than static (4.2.3)',
        'cells whose mean reach is at least 80 % of the best cell of any strategy',
        holds, '; '.join(parts)))
    return checks
