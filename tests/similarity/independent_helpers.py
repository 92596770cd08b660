# ruff: noqa
"""Problem 1: A* motion planning on a grid (AA274A HW2 interface).

Implement the four methods that raise NotImplementedError: ``is_free``,
``distance``, ``get_neighbors`` and ``solve``. Everything else is given; read it, because
``solve`` relies on it (``find_best_est_cost_through`` and
``reconstruct_path`` in particular).
"""

from collections.abc import MutableSet

import numpy as np
import matplotlib.pyplot as plt

from utils import plot_line_segments


class OpenSet(MutableSet):
    """A set that remembers the order in which states entered it.

    It behaves like the built-in ``set`` (``add``, ``remove``, ``discard``,
    ``in``, ``len``, iteration, ``union`` and the ``|``, ``&``, ``-``
    operators), but iterates in insertion order, so that
    ``find_best_est_cost_through`` can break ties by "first into the open
    set". A state that is removed and added again counts as entering anew.
    """

    def __init__(self, states=()):
        self._order = dict.fromkeys(states)

    def __contains__(self, x):
        return x in self._order

    def __iter__(self):
        return iter(self._order)

    def __len__(self):
        return len(self._order)

    def add(self, x):
        self._order.setdefault(x, None)

    def discard(self, x):
        self._order.pop(x, None)

    def union(self, *others):
        result = OpenSet(self)
        for other in others:
            result |= other
        return result

    def copy(self):
        return OpenSet(self)

    def __repr__(self):
        return "OpenSet({})".format(list(self._order))


class AStar(object):
    """Represents a motion planning problem to be solved using A*."""

    def __init__(self, statespace_lo, statespace_hi, x_init, x_goal, occupancy, resolution=1):
        self.statespace_lo = statespace_lo  # state space lower bound (e.g., [-5, -5])
        self.statespace_hi = statespace_hi  # state space upper bound (e.g., [5, 5])
        self.occupancy = occupancy          # occupancy grid (a DetOccupancyGrid2D object)
        self.resolution = resolution        # resolution of the discretization of state space (cell/m)
        self.x_offset = x_init              # the grid is anchored at the start state
        self.x_init = self.snap_to_grid(x_init)    # initial state
        self.x_goal = self.snap_to_grid(x_goal)    # goal state

        self.closed_set = set()    # the states that have been expanded
        self.open_set = OpenSet()  # the states that are candidates for future expansion

        self.est_cost_through = {}  # estimated cost from start to goal through each state (f score)
        self.cost_to_arrive = {}    # cost-to-arrive at each state from the start (g score)
        self.came_from = {}         # each state's parent, to reconstruct the path

        self.open_set.add(self.x_init)
        self.cost_to_arrive[self.x_init] = 0
        self.est_cost_through[self.x_init] = self.distance(self.x_init, self.x_goal)

        self.path = None  # the final path as a list of states

    def is_free(self, x):
        """Checks if a given state x is free, meaning it is inside the bounds
        of the map and is not inside any obstacle.

        Inputs:
            x: state tuple
        Output:
            Boolean True/False
        Hint: self.occupancy is a DetOccupancyGrid2D object, take a look at
              its methods for what might be useful here. The bounds are
              inclusive: a state on the boundary of the state space is inside.
        """
        return self._within_bounds(x) and self.occupancy.is_free(x)

    def distance(self, x1, x2):
        """Computes the Euclidean distance between two states.

        Inputs:
            x1: first state tuple
            x2: second state tuple
        Output:
            Float Euclidean distance

        HINT: This should be one line. Look at np.linalg.norm()
        """
        difference = np.subtract(x1, x2)
        return float(np.sqrt(np.dot(difference, difference)))

    def snap_to_grid(self, x):
        """Returns the closest point on the grid anchored at the start state.

        Inputs:
            x: tuple state
        Output:
            A tuple that represents the closest point to x on the discrete
            state grid
        """
        return (
            self.resolution * round((x[0] - self.x_offset[0]) / self.resolution) + self.x_offset[0],
            self.resolution * round((x[1] - self.x_offset[1]) / self.resolution) + self.x_offset[1],
        )

    def get_neighbors(self, x):
        """Gets the FREE neighbor states of a given state x. Assumes a motion
        model where we can move up, down, left, right, or along the diagonals
        by an amount equal to self.resolution.

        Inputs:
            x: tuple state
        Ouput:
            List of neighbors that are free, as a list of TUPLES

        HINTS: Use self.is_free to check whether a given state is indeed
               free. Use self.snap_to_grid (see above) to ensure that the
               neighbors you compute are actually on the grid, i.e., if you
               were to compute a neighbor by simply adding/subtracting
               self.resolution from x, numerical errors could creep in over
               the course of many additions and cause grid point equality
               checks to fail. To remedy this, use self.snap_to_grid on every
               neighbor to ensure all states are on the grid.
        """
        step = self.resolution
        offsets = [(step, 0), (-step, 0), (0, step), (0, -step),
                   (step, step), (step, -step), (-step, step), (-step, -step)]
        result = []
        for ox, oy in offsets:
            moved = self.snap_to_grid((x[0] + ox, x[1] + oy))
            if self.is_free(moved):
                result.append(moved)
        return result

    def find_best_est_cost_through(self):
        """Gets the state in open_set that has the lowest est_cost_through.

        Ties are broken by the larger cost_to_arrive (the state deeper along
        its path, with the smaller heuristic), then by the state that entered
        the open set first.

        Output: A tuple, the state found in open_set that has the lowest
                est_cost_through
        """
        return min(
            self.open_set,
            key=lambda x: (self.est_cost_through[x], -self.cost_to_arrive[x]),
        )

    def reconstruct_path(self):
        """Use the came_from map to reconstruct a path from the initial
        location to the goal location.

        Output:
            A list of tuples, which is a list of the states that go from start
            to goal
        """
        path = [self.x_goal]
        current = path[-1]
        while current != self.x_init:
            if len(path) > len(self.came_from):
                # Parents that loop back would make this walk endless.
                raise RuntimeError("came_from has a cycle: following the parents from "
                                   "x_goal never reaches x_init")
            path.append(self.came_from[current])
            current = path[-1]
        return list(reversed(path))

    def plot_path(self, fig_num=0, show_init_label=True):
        """Plots the path found in self.path and the obstacles."""
        if not self.path:
            return

        self.occupancy.plot(fig_num)

        solution_path = np.asarray(self.path)
        plt.plot(solution_path[:, 0], solution_path[:, 1], color="green", linewidth=2,
                 label="A* solution path", zorder=10)
        plt.scatter([self.x_init[0], self.x_goal[0]], [self.x_init[1], self.x_goal[1]],
                    color="green", s=30, zorder=10)
        if show_init_label:
            plt.annotate(r"$x_{init}$", np.array(self.x_init) + np.array([.2, .2]), fontsize=16)
        plt.annotate(r"$x_{goal}$", np.array(self.x_goal) + np.array([.2, .2]), fontsize=16)
        plt.legend(loc="upper center", bbox_to_anchor=(0.5, -0.03), fancybox=True, ncol=3)

        plt.axis([0, self.occupancy.width, 0, self.occupancy.height])

    def plot_tree(self, point_size=15):
        """Plots the search tree: an edge from each state to its parent."""
        plot_line_segments([(x, self.came_from[x]) for x in self.open_set if x != self.x_init],
                           linewidth=1, color="blue", alpha=0.2)
        plot_line_segments([(x, self.came_from[x]) for x in self.closed_set if x != self.x_init],
                           linewidth=1, color="blue", alpha=0.2)
        px = [x[0] for x in self.open_set | self.closed_set if x != self.x_init and x != self.x_goal]
        py = [x[1] for x in self.open_set | self.closed_set if x != self.x_init and x != self.x_goal]
        plt.scatter(px, py, color="blue", s=point_size, zorder=10, alpha=0.2)

    def _within_bounds(self, point):
        """True when point lies in the state space (edges included)."""
        for axis in range(2):
            if point[axis] < self.statespace_lo[axis] or point[axis] > self.statespace_hi[axis]:
                return False
        return True

    def _heuristic(self, state):
        """Straight-line distance to the goal."""
        return self.distance(state, self.x_goal)

    def _relax(self, parent, child):
        """Route child through parent if that is cheaper; report whether it was."""
        candidate = self.cost_to_arrive[parent] + self.distance(parent, child)
        if child in self.open_set and candidate >= self.cost_to_arrive[child]:
            return False
        self.cost_to_arrive[child] = candidate
        self.est_cost_through[child] = candidate + self._heuristic(child)
        self.came_from[child] = parent
        return True

    def solve(self):
        """Solves the planning problem using the A* search algorithm. It
        places the solution as a list of tuples (each representing a state)
        that go from self.x_init to self.x_goal inside the variable self.path.

        Input:
            None
        Output:
            Boolean, True if a solution from x_init to x_goal was found (and
            self.path holds it), False otherwise (self.path stays None)

        HINTS: The closed set is a built-in set() and the open set an
               OpenSet, which behaves like one: .add(item), .remove(item) and
               "item in set". Pop the next state with
               self.find_best_est_cost_through(), test for the goal when a
               state is popped (not when it is generated), and use
               self.distance(x, self.x_goal) as the heuristic.
        """
        while self.open_set:
            current = self.find_best_est_cost_through()
            if current == self.x_goal:
                self.path = self.reconstruct_path()
                return True
            self.open_set.remove(current)
            self.closed_set.add(current)
            for neighbor in self.get_neighbors(current):
                if neighbor not in self.closed_set and self._relax(current, neighbor):
                    self.open_set.add(neighbor)
        return False


class DetOccupancyGrid2D(object):
    """A 2D state space grid with a set of rectangular obstacles. The grid is
    fully deterministic.

    Each obstacle is ``((x_lo, y_lo), (x_hi, y_hi))``; for safety it is grown
    by 1% of the world's width (in x) and height (in y) on every side.
    """

    def __init__(self, width, height, obstacles):
        self.width = width
        self.height = height
        self.obstacles = obstacles

    def is_free(self, x):
        """Verifies that point is not inside any obstacles by some margin."""
        for obs in self.obstacles:
            if x[0] >= obs[0][0] - self.width * .01 and \
               x[0] <= obs[1][0] + self.width * .01 and \
               x[1] >= obs[0][1] - self.height * .01 and \
               x[1] <= obs[1][1] + self.height * .01:
                return False
        return True

    def plot(self, fig_num=0):
        """Plots the space and its obstacles."""
        fig = plt.figure(fig_num)
        ax = fig.add_subplot(111, aspect="equal")
        for obs in self.obstacles:
            ax.add_patch(plt.Rectangle(obs[0], obs[1][0] - obs[0][0], obs[1][1] - obs[0][1]))
        ax.set(xlim=(0, self.width), ylim=(0, self.height))
