"""From an object to ranked grasps: the screen, the complete search, quality, holding and ranking.

Holds the closed-form screen and plane refinement (``screening``), the search of one circle
(``search``) and its Lipschitz certificates of members that sink (``certificates``), friction cones
and the grasp wrench space (``wrenches``, ``wrenchspace``, ``quality``), whether a grasp holds its
object: the continuous contact (``contactset``), conic programs (``conic``), the least squeeze in
exact cones (``squeeze``), the exact cones' epsilon (``conewrench``), the arm's rod statics and
limits (``rodstatics``), the payload (``payload``) and their steps per grasp (``holding``); the
ranking (``ranking``), the grasp value types (``grasps``) and the whole pipeline (``pipeline``:
``grasp`` and ``grasp_object``).

May import: ``core``, ``runtime``, ``viz``, ``exact``, ``optim``, ``solving``, ``objects``.
"""
