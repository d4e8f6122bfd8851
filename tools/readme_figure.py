"""The README's picture, from the example bags: the flown circle against its reference, and the
thrust command over time with the instants each mode transmitted.

    ./quad python tools/readme_figure.py [bags/demo] [docs/flight.png]
"""

from __future__ import annotations

import sys
from pathlib import Path

from quad_bag.report import flight_data
from quad_bag.store import read_bag

WINDOW_S = (6.0, 10.0)


def main(bags: Path, out: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    runs = {mode: flight_data(read_bag(bags / mode, allow_incomplete=False)) for mode in ('periodic', 'event')}
    fig = plt.figure(figsize=(11, 4.4))
    grid = fig.add_gridspec(2, 2, width_ratios=[1, 1.7], height_ratios=[3, 1])
    ax_xy, ax_u, ax_ev = fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    event = runs['event']
    ax_xy.plot(event['reference'][3][:, 0], event['reference'][3][:, 1], 'k--', lw=1, label='reference')
    ax_xy.plot(event['odom'][3][:, 0], event['odom'][3][:, 1], lw=1, label='flown (event mode)')
    ax_xy.set(xlabel='x (m, ENU)', ylabel='y (m)', title='demo: 1 m circle at 1 m, 20 s', aspect='equal')
    ax_xy.legend(loc='center', fontsize=8)
    sends = []
    for mode, color in (('periodic', '0.55'), ('event', 'C1')):
        t, u = runs[mode]['control'][2], runs[mode]['control'][3]
        t = t - t[0]
        ax_u.step(t, u[:, 1], where='post', color=color, lw=1.0, label=f'{mode}: {len(t)} messages in 20 s')
        sends.append(t)
    ax_u.set(ylabel='held roll torque (N m)', xlim=WINDOW_S, title='what the attitude loop sent on control')
    ax_u.tick_params(labelbottom=False)
    ax_u.legend(loc='upper right', fontsize=8)
    ax_ev.eventplot(sends, colors=['0.55', 'C1'], lineoffsets=[1, 0], linelengths=0.8, linewidths=0.8)
    ax_ev.set(xlim=WINDOW_S, xlabel='time (s)', yticks=[1, 0], yticklabels=['periodic', 'event'])
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    print(out)


if __name__ == '__main__':
    args = sys.argv[1:]
    main(Path(args[0] if args else 'bags/demo'), Path(args[1] if len(args) > 1 else 'docs/flight.png'))
