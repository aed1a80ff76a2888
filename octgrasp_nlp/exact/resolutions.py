"""Every grid resolution of the exact methods, named once.

The exact methods sample Model 1's solution set on grids: over (k1, s1),
where the closed form (:mod:`closedform`) gives phi1 and section 2 at every
node (:mod:`k1s1_grid`), and over (k1, phi1), where s1's roots are
bracketed on samples of its range and refined (:mod:`cospherical`,
:mod:`k1phi1_grid`, :mod:`map_refinement`).  Each size is a trade of time
for what a coarser grid misses; the comment beside it says who uses it and
why it is that size.  Sizes are node counts along each axis, end points
included.  (The sweep's step, a fraction of each range, is an option:
:attr:`options.SolveOptions.sweep_step`.)
"""

from __future__ import annotations

# -- (k1, s1) grids of closed-form solutions (:mod:`k1s1_grid`) ---------------

#: (k1 values, s1 values) of the grid whose solutions are the grasp search's
#: members (:func:`k1s1_grid.s1_families`, 7 ms a circle): members to try,
#: not a census.
SEARCH_S1_GRID = (41, 29)

#: (k1 values at most, s1 values) of the grid that completes a solve's family
#: map (:func:`k1s1_grid.complete_through_s1`): members the (k1, phi1) map
#: misses where s1 changes fast with phi1, and the links joining its pieces.
SOLVE_S1_GRID = (81, 57)

#: (k1 rows, s1 columns) of the grid the on-line planner keeps current
#: (:class:`background_grid.BackgroundGrid`), its rows over the k1 span the
#: tracks occupy; also the near search's closed-form starts.
BACKGROUND_GRID = (96, 57)

#: Sides of the ever finer square (k1, s1) grids of the fastest first grasp
#: (:func:`closedform.first_solution`, the screen's test): 9 x 9 nodes
#: first, and the finer ones nested in the last (every other node of 65 is
#: one of 33), so that the last is evaluated once.
FIRST_SOLUTION_SIZES = (9, 33, 65)

# -- (k1, phi1) grids of s1 roots (:mod:`k1phi1_grid`, :mod:`map_refinement`) --

#: (k1, phi1) points of the adaptive map's coarse pass (what finds the
#: families the (k1, phi1) grid can see: a 21 x 45 one missed families on 3
#: of 32 circles of a bottle).
MAP_COARSE = (41, 90)

#: The adaptive map's refinement of its coarse step near solutions: a
#: solve's, and the grasp search's fallback map's (refined less: members to
#: try).
SOLVE_REFINE = 8
SEARCH_REFINE = 2

#: A map's whole resolution, as :func:`familymap.family_map` takes it: the
#: adaptive map's (coarse grid, refinement) and the (k1, s1) grid's that
#: completes it.  A solve's, and the grasp search's (when its (k1, s1) grid
#: finds nothing).
SOLVE_RESOLUTION = (MAP_COARSE, SOLVE_REFINE, SOLVE_S1_GRID)
SEARCH_RESOLUTION = (MAP_COARSE, SEARCH_REFINE, SEARCH_S1_GRID)

#: (k1, phi1) points of the grid whose free axis is searched when the other
#: of k1 and phi1 is pinned.
PINNED_GRID = (481, 720)

#: (k1, phi1) points of a product grid when none is given
#: (:func:`k1phi1_grid.default_grid`).
PRODUCT_GRID = (121, 180)

# -- samples of s1's range for bracketing its roots (:mod:`cospherical`) ----

#: Samples of F over s1's range per (k1, phi1) pin: two roots closer than a
#: step (where the solution set folds) can be missed.
S1_SAMPLES = 64

#: The same at a single pin (k1 and phi1 both pinned, or a fixed prefix's
#: pin, :mod:`prefix_reduction`): one pin can afford a fine bracketing.
PIN_S1_SAMPLES = 256

#: Illinois (regula falsi) steps per bracket of an s1 root.
ROOT_ITERATIONS = 16
