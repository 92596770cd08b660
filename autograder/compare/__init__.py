"""``astar-kit compare``: Dijkstra, A*, weighted A* and greedy side by side.

The command runs the kit's own planners (:mod:`autograder.planners`) on one
map and prints, for each priority rule, the states expanded, the path cost
and that cost relative to the oracle's optimum: Chapter 7's speed-quality
table, measured instead of illustrated.
"""
