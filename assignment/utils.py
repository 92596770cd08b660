"""Helpers for Problem 1: plotting and random planning problems."""

import numpy as np
import matplotlib.pyplot as plt
from matplotlib import collections as mc


def plot_line_segments(segments, **kwargs):
    """Draws a list of line segments ``[((x1, y1), (x2, y2)), ...]`` on the
    current axes; keyword arguments go to matplotlib's LineCollection."""
    if not segments:
        return
    plt.gca().add_collection(mc.LineCollection(np.asarray(segments, dtype=float), **kwargs))


def generate_planning_problem(width, height, num_obs, min_size, max_size, seed=None):
    """Draws a random world with rectangular obstacles, a free start and a
    free goal.

    Parameters
    ----------
    width, height : int
        Size of the world; states range over [0, width] x [0, height].
    num_obs : int
        Number of obstacles.
    min_size, max_size : float
        Range of each obstacle's side length.
    seed : int, optional
        Seed of the random generator; the same seed gives the same world.

    Returns
    -------
    occupancy : DetOccupancyGrid2D
    x_init, x_goal : tuple of float
        Free start and goal, both inside the bounds.
    """
    from P1_astar import DetOccupancyGrid2D

    rng = np.random.default_rng(seed)
    x_margin = width * 0.1
    y_margin = height * 0.1
    obs_corners_x = rng.uniform(-x_margin, width + x_margin, num_obs)
    obs_corners_y = rng.uniform(-y_margin, height + y_margin, num_obs)
    obs_lower_corners = np.vstack([obs_corners_x, obs_corners_y]).T
    obs_sizes = rng.uniform(min_size, max_size, (num_obs, 2))
    obs_upper_corners = obs_lower_corners + obs_sizes
    obstacles = [(tuple(lo), tuple(hi)) for lo, hi in zip(obs_lower_corners, obs_upper_corners)]
    occupancy = DetOccupancyGrid2D(width, height, obstacles)

    def random_free_state():
        while True:
            x = (float(rng.uniform(0, width)), float(rng.uniform(0, height)))
            if occupancy.is_free(x):
                return x

    return occupancy, random_free_state(), random_free_state()
