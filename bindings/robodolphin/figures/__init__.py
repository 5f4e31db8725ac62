"""Figures of the study (the paper's Figs. 3-9) and drawings of the robot.

Each function draws on ``ax`` when given (so a notebook can place and restyle
it) or on a new figure, and returns the matplotlib ``Figure``; saving is the
caller's (``save``: PNG at a publishable dpi, plus SVG/PDF on request).
Every figure is drawn inside the one style (``robodolphin.style``).  No
pyplot: figures use the Agg canvas, so the global backend is left alone.
"""

from ..style import key_label, new_figure, save, save_all, styled  # noqa: F401  (the figure API in one place)
from .paper import joint_angles, ks_curve, speed_map, speeds_over_time, torques_over_period  # noqa: F401
from .cycle import phase_portrait  # noqa: F401
from .robot import robot_outline, snapshot_strip, stroke_events, stroke_phases, tracks  # noqa: F401
from .studies import (grid_lines, grid_map, links_study, optimize_map, pareto_front, search_path,  # noqa: F401
                      spans_decades)
from .spatial import maneuver_lines, maneuver_path, paths_compared, track_3d, turn_lines  # noqa: F401
