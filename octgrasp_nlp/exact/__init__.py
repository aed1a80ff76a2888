"""Exact solutions without the NLP: the co-spherical reduction and what is built on it.

Holds the reduction (``cospherical``, one scalar equation in s1 for each (k1, phi1)), its closed form
at given (k1, s1) (``closedform``), bracketed root finding (``roots``), the reduction behind a fixed
prefix for n-section arms (``prefix_reduction``), Model 2's constructions (``model2``), each model's
geometric necessary conditions (``necessary``: can the sections before the circle reach it), the paper's
sweep (``sweep``), and the family map: solutions over (k1, phi1) (``k1phi1_grid``), refined where
needed (``map_refinement``), completed by the (k1, s1) grid (``k1s1_grid``), joined into families
(``families``, ``familymap``), and the grid the on-line planner keeps current (``background_grid``).
Every grid's size is named once, in ``resolutions``.

May import: ``core``. Independent of ``optim``.
"""
