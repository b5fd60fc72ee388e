"""A trial's final state as a picture: nest, prey, robots in LED colours, chain edges, tracks."""

from pathlib import Path

import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
import numpy as np  # noqa: E402
from sbot_core import colours as C  # noqa: E402
from sbot_core.experiments.scoring import NEST_NODE, score_step, TrialScore  # noqa: E402

#: Matplotlib colours of the LED codes (and of the nest and prey).
RGB = {C.NONE: '#777777', C.BLUE: '#1f4fff', C.GREEN: '#1fb33a', C.RED: '#e0201a',
       C.WHITE: '#ffffff', C.NEST: '#f2c200', C.PREY: '#a437c8'}
STATE_NAMES = ('forward', 'backward', 'last', 'not last', 'lost chain', 'lost robots')


def draw_trial(ax, positions: np.ndarray, yaws: np.ndarray, colours: np.ndarray, nest,
               prey, r_sbot: float = 0.059, r_nest: float = 0.12, r_prey: float = 0.12,
               d_camera: float = 0.5, tracks: bool = True, step: int = -1) -> None:
    """Draw step `step` of a (T, N, 2) series on `ax`, with every robot's track up to it."""
    final_xy, final_colour = positions[step], colours[step]
    if tracks and len(positions) > 1:
        upto = positions[:len(positions) + step + 1 if step < 0 else step + 1]
        for i in range(positions.shape[1]):
            ax.plot(upto[:, i, 0], upto[:, i, 1], '-', lw=0.6, alpha=0.45,
                    color=RGB.get(int(final_colour[i]), '#999999') if final_colour[i] != C.WHITE
                    else '#8a8a8a', zorder=1)
    ax.add_patch(Circle(nest, r_nest, color=RGB[C.NEST], ec='k', lw=0.8, zorder=3))
    ax.add_patch(Circle(nest, r_nest + d_camera, fill=False, ls=':', lw=0.6, ec='#b89400',
                        zorder=2))
    if prey is not None:
        ax.add_patch(Circle(prey, r_prey, color=RGB[C.PREY], ec='k', lw=0.8, zorder=3))
        ax.add_patch(Circle(prey, r_prey + d_camera, fill=False, ls=':', lw=0.6, ec=RGB[C.PREY],
                            zorder=2))
    score = score_step(final_xy, final_colour, nest, prey)
    for a, b in score.edges:
        pa = np.asarray(nest) if a == NEST_NODE else final_xy[a]
        pb = final_xy[b]
        ax.plot([pa[0], pb[0]], [pa[1], pb[1]], '-', color='k', lw=1.6, zorder=4)
    for i, (xy, colour) in enumerate(zip(final_xy, final_colour)):
        ax.add_patch(Circle(xy, r_sbot, facecolor=RGB.get(int(colour), '#777777'), ec='k',
                            lw=0.8, zorder=5))
        yaw = yaws[step][i]
        ax.plot([xy[0], xy[0] + r_sbot * np.cos(yaw)], [xy[1], xy[1] + r_sbot * np.sin(yaw)],
                '-', color='k', lw=0.8, zorder=6)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.grid(True, lw=0.3, alpha=0.5)
    points = [final_xy.reshape(-1, 2), np.asarray(nest).reshape(1, 2)]
    if tracks:
        points.append(positions.reshape(-1, 2))
    if prey is not None:
        points.append(np.asarray(prey).reshape(1, 2))
    allp = np.concatenate(points)
    lo, hi = allp.min(axis=0) - 0.4, allp.max(axis=0) + 0.4
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])


def legend_handles() -> list:
    """Legend entries for the colours draw_trial uses."""
    handles = [plt.Line2D([], [], marker='o', ls='', markerfacecolor=RGB[c],
                          markeredgecolor='k', label=label)
               for c, label in ((C.NEST, 'nest'), (C.PREY, 'prey'), (C.BLUE, 'chain: blue'),
                                (C.GREEN, 'chain: green'), (C.RED, 'chain: red'),
                                (C.WHITE, 'explorer / lost'))]
    handles.append(plt.Line2D([], [], color='k', lw=1.6, label='chain edge'))
    return handles


def write_picture(out: Path, positions, yaws, colours, nest, prey, score: TrialScore,
                  title: str) -> Path:
    fig, ax = plt.subplots(figsize=(8, 8), dpi=110)
    draw_trial(ax, np.asarray(positions), np.asarray(yaws), np.asarray(colours), nest, prey)
    outcome = ''
    if score.has_prey:
        outcome = (f'prey found at {score.completion_time:.1f} s' if score.success
                   else 'prey not found')
    ax.set_title(f'{title}\nchains {score.chains}, max distance {score.max_distance:.2f} m'
                 + (f', {outcome}' if outcome else ''), fontsize=10)
    ax.legend(handles=legend_handles(), loc='upper left', fontsize=8, framealpha=0.85)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    plt.close(fig)
    return out
