"""Array layout shared by the Python side and the Numba kernels (named row / slot indices).

Particles (internal order, re-sorted into cell order now and then) are one float64 array
``pf`` of shape (N_FIELDS, N), one row per quantity (structure of arrays)::

    X, Z        position (m); x is wrapped into the periodic box only at a neighbour rebuild
    VX, VZ, W   velocity at the half step t − dt/2 (m/s) and spin ω_y (rad/s), leapfrog state
    FX, FZ, TQ  contact force (N) and torque τ_y (N m) at the current positions
    R, M        radius (m), mass (kg)
    INVM, INVI  1/m, 1/I with I = (2/5) m r²
    FREEX, FREEZ, FREEW   1.0 for a free degree of freedom, 0.0 for a blocked one
    XREF, ZREF  positions at the last neighbour rebuild

``pid`` (N,) int64 holds each row's permanent particle id.

Contact history lives with the candidate pair list (LAMMPS-style): ``pij`` (2, P) int32 rows
PI, PJ (a, b): the pairs touching at the last rebuild, then the others, each part in build
order (the pairs of one a consecutive); ``pp`` (PAIR_FIELDS, P) float64
rows PS (periodic shift added to x_b − x_a), PCN (the pair's c_n), PFT (F_t),
PFN (last F_n);
``ptouch`` (P,) int8, 1 when the pair touched at the last force evaluation. In 2D the signed
F_t along t = (−n_z, n_x) does not depend on which grain is called a (swapping them flips both
n and t), so the list may name a pair either way. At a rebuild the touching pairs' history goes
into fixed slots of the grain with the smaller permanent id, keyed by the other's permanent id
(``skey``, ``sft``, ``sfn`` (N, S), ``scount`` (N,)), and the new list takes it back from
there, so no rebuild or re-sort loses it. Wall contacts keep theirs per grain and wall:
``wft``, ``wfn`` (N, n_walls) float64 and ``wtouch`` (N, n_walls) int8.

Scalars travel in ``par`` (float64, P_FIELDS) and ``meta`` (int64, M_FIELDS).
"""

X, Z, VX, VZ, W, FX, FZ, TQ, R, M, INVM, INVI, FREEX, FREEZ, FREEW, XREF, ZREF = range(17)
N_FIELDS = 17

# par: run parameters
(
    P_DT,
    P_GX,
    P_GZ,
    P_KN,
    P_YOUNG,
    P_NU,
    P_ZETA,
    P_MU,
    P_SKIN,
    P_MAXOV,
    P_PERIODIC,
    P_XMIN,
    P_XMAX,
    P_CUNDALL,
    P_WALL_HALF_MASS,
    P_RADIUS_STIFF,
    P_MIN_FRICTION,
) = range(17)
P_FIELDS = 17

# meta: integer state of the neighbour machinery
M_NPAIRS, M_REBUILD, M_SINCE_SORT, M_REBUILDS, M_RESORT_INTERVAL, M_STEP = range(6)
M_FIELDS = 6

PI, PJ = 0, 1
PS, PCN, PFT, PFN = range(4)
PAIR_FIELDS = 4

#: marker for "no partner" in status reports
EMPTY = -(2**62)

# status codes returned by the stepping kernel
OK = 0
BLOWUP_OVERLAP = 1
BLOWUP_NAN = 2
# status array: [code, internal index, partner key, step]; status_f: [overlap ratio]
S_CODE, S_INDEX, S_PARTNER, S_STEP = range(4)
