"""Numba kernels of the coarse-graining: exact disc–rectangle areas and branch segments cut into cells.

All kernels work on a grid given by strictly increasing edge arrays ``x_edges`` (nx+1,) and
``z_edges`` (nz+1,); cell (k, l) is ``[z_edges[k], z_edges[k+1]) × [x_edges[l], x_edges[l+1])``
and every per-cell array is shaped (nz, nx). ``period`` is the length of a periodic x domain
(``x_edges[-1] - x_edges[0]``) or 0.0 for an open one. The kernels add into the arrays they
are given (time sums); they never allocate per-cell output.
"""

import math

import numpy as np

from granjump.jit import njit

# The integration pieces of a disc-rectangle area: the two ends plus ±√(r² − level²) for both levels.
_MAX_BREAKS = 6


@njit
def _chord_primitive(x, r):
    """P(x) = ∫₀ˣ √(r² − s²) ds = ½ (x q + r² asin(x/r)), q = √(r² − x²), for x clamped to [−r, r].

    Near x = ±r both terms are ill-conditioned as written: q is computed as √((r − x)(r + x))
    and asin(x/r) as atan2(x, q), which keeps full relative precision there.
    """
    x = min(max(x, -r), r)
    q = math.sqrt((r - x) * (r + x))
    return 0.5 * (x * q + r * r * math.atan2(x, q))


@njit
def _sort_head(values, n):
    """Sort values[:n] in place (insertion sort: n is a handful here, and nothing is allocated)."""
    for k in range(1, n):
        item = values[k]
        m = k - 1
        while m >= 0 and values[m] > item:
            values[m + 1] = values[m]
            m -= 1
        values[m + 1] = item


@njit
def disc_rectangle_area(cx, cz, r, x0, x1, z0, z1):
    """Exact area of the disc |p − c| ≤ r inside the rectangle [x0, x1] × [z0, z1] (see ``_disc_rectangle_area``)."""
    return _disc_rectangle_area(cx, cz, r, x0, x1, z0, z1, np.empty(_MAX_BREAKS))


@njit
def _disc_rectangle_area(cx, cz, r, x0, x1, z0, z1, breaks):
    """Exact area of the disc |p − c| ≤ r inside the rectangle [x0, x1] × [z0, z1].

    With a = max(x0 − cx, −r), b = min(x1 − cx, r), lo = z0 − cz, hi = z1 − cz and
    s(x) = √(r² − x²), the area is ∫ₐᵇ max(0, min(hi, s) − max(lo, −s)) dx. The integrand is
    smooth between the break points x = ±√(r² − hi²), ±√(r² − lo²); on each piece its two
    ends are either a constant (hi or lo) or the chord ±s, integrated with the primitive
    P(x) = ½ (x s + r² asin(x/r)). The result is exact up to rounding: a disc inside the
    rectangle gives πr² (2 (P(r) − P(−r))). ``breaks`` is scratch space of _MAX_BREAKS floats.
    """
    a = max(x0 - cx, -r)
    b = min(x1 - cx, r)
    lo = z0 - cz
    hi = z1 - cz
    if a >= b or lo >= hi or lo >= r or hi <= -r:
        return 0.0
    n = 0
    breaks[n] = a
    n += 1
    for level in (hi, lo):
        if abs(level) < r:
            half = math.sqrt((r - level) * (r + level))
            for candidate in (-half, half):
                if a < candidate < b:
                    breaks[n] = candidate
                    n += 1
    breaks[n] = b
    n += 1
    _sort_head(breaks, n)
    area = 0.0
    for k in range(n - 1):
        u = breaks[k]
        v = breaks[k + 1]
        if v <= u:
            continue
        middle = 0.5 * (u + v)
        s = math.sqrt((r - middle) * (r + middle))
        # at a tangent level (hi = r or lo = −r) the chord touches the level only at the
        # midpoint and is the bound everywhere else on the piece: ties go to the chord
        top_is_chord = s <= hi
        bottom_is_chord = -s >= lo
        top = s if top_is_chord else hi
        bottom = -s if bottom_is_chord else lo
        if top <= bottom:
            continue
        chord_integral = _chord_primitive(v, r) - _chord_primitive(u, r)
        top_integral = chord_integral if top_is_chord else hi * (v - u)
        bottom_integral = -chord_integral if bottom_is_chord else lo * (v - u)
        area += top_integral - bottom_integral
    return area


@njit
def _wrap(x, x_min, period):
    """x brought into [x_min, x_min + period) on a periodic domain; unchanged when period = 0."""
    if period > 0.0:
        wrapped = x_min + (x - x_min) % period
        # (−ε) % period rounds to period itself: fold that back onto the first cell
        return wrapped if wrapped < x_min + period else x_min
    return x


@njit
def _cell_index(edges, value, per_width):
    """Index k with edges[k] ≤ value < edges[k+1], or −1 outside the grid (``per_width``: cells
    per unit length, the guess of ``_edges_below``)."""
    k = _edges_below(edges, value, True, per_width) - 1
    if k < 0 or k >= edges.shape[0] - 1:
        return -1
    return k


@njit
def _per_width(edges):
    """Cells per unit length of a grid's ``edges`` (the guess of ``_edges_below``)."""
    return (edges.shape[0] - 1) / (edges[-1] - edges[0])


@njit
def _edges_below(edges, value, inclusive, per_width):
    """``np.searchsorted(edges, value, side="right" if inclusive else "left")``: how many edges
    lie below ``value`` (or at it, if ``inclusive``), found from the guess (value − edges[0]) ·
    ``per_width`` and a walk to the exact count, a step or two on a near-uniform grid."""
    n = edges.shape[0]
    guess = (value - edges[0]) * per_width + 1.0
    k = 0 if not guess > 0.0 else (n if guess >= n else int(guess))
    if inclusive:
        while k > 0 and edges[k - 1] > value:
            k -= 1
        while k < n and edges[k] <= value:
            k += 1
    else:
        while k > 0 and edges[k - 1] >= value:
            k -= 1
        while k < n and edges[k] < value:
            k += 1
    return k


@njit
def _quadrant_area(level, c, p_c, x, p_x, r):
    """Area of the disc of radius r at the origin with z <= ``level`` and x <= ``x``, both
    already clamped to [−r, r]; c = √(r² − level²), p_c = P(c) and p_x = P(x) with P the chord
    primitive (``_chord_primitive``), so that a grain's nodes share their square roots and arcs.

    The integrand over x is min(level, s) + s (s = √(r² − x²)) for level ≥ 0, which is 2 s for
    |x| ≥ c and level + s inside, and (level + s)₊ for level < 0, non-zero only for |x| < c.
    """
    p_low = -0.25 * math.pi * r * r  # P(−r)
    if level >= 0.0:
        left = p_x if x < -c else -p_c  # P(min(x, −c))
        right = p_x if x > c else p_c  # P(max(x, c))
        return (p_x - p_low) + (left - p_low) + level * (min(max(x, -c), c) + c) + (right - p_c)
    inside = min(max(x, -c), c)
    p_inside = p_x if -c < x < c else (p_c if x >= c else -p_c)
    return p_inside + p_c + level * (inside + c)


@njit
def _clamped_primitive(value, r):
    """(v, P(v)) for v = value clamped to [−r, r]: an edge beyond the disc needs no arc."""
    quarter = 0.25 * math.pi * r * r  # P(r)
    if value <= -r:
        return -r, -quarter
    if value >= r:
        return r, quarter
    return value, _chord_primitive(value, r)


@njit
def _disc_patch(cx, cz, r, x_edges, z_edges, kx0, kx1, kz0, kz1, xs, p_x, corners, patch):
    """The exact areas of the disc (centre (cx, cz), radius r) in the cells kz0 ≤ kz < kz1,
    kx0 ≤ kx < kx1, into patch[kz − kz0, kx − kx0].

    Each cell's area is a difference of the disc's quadrant areas at its four corners
    (``_quadrant_area``, kept per corner in ``corners``): one arc per edge that cuts the disc
    instead of several per cell, the same areas as ``disc_rectangle_area`` up to rounding (a
    few ulps of πr²; a cell the disc misses gets exactly 0).
    """
    n_x = kx1 - kx0 + 1
    for i in range(n_x):
        xs[i], p_x[i] = _clamped_primitive(x_edges[kx0 + i] - cx, r)
    for j in range(kz1 - kz0 + 1):
        level = min(max(z_edges[kz0 + j] - cz, -r), r)
        chord = math.sqrt((r - level) * (r + level))
        p_chord = _chord_primitive(chord, r) if chord > 0.0 else 0.0
        for i in range(n_x):
            corners[j, i] = _quadrant_area(level, chord, p_chord, xs[i], p_x[i], r)
    rounding = 16.0 * np.finfo(np.float64).eps * r * r
    for j in range(kz1 - kz0):
        for i in range(kx1 - kx0):
            area = corners[j + 1, i + 1] - corners[j + 1, i] - corners[j, i + 1] + corners[j, i]
            patch[j, i] = area if area > rounding else 0.0


@njit
def _patch_scratch(radii, edges):
    """Scratch for ``_disc_patch``: the most edges a disc of ``radii`` (at least one) can span on ``edges``."""
    widths = edges[1:] - edges[:-1]
    return min(edges.shape[0], int(2.0 * radii.max() / widths.min()) + 3)


@njit
def deposit_discs(
    positions,
    velocities,
    radii,
    masses,
    x_edges,
    z_edges,
    period,
    area_sum,
    mass_sum,
    momentum_x_sum,
    momentum_z_sum,
    momentum_xx_sum,
    momentum_zz_sum,
    momentum_xz_sum,
    moments,
):
    """Add one sample's disc cross-sections, mass and momenta to the per-cell sums.

    For disc p (centre c_p, radius r_p, mass m_p, velocity u_p) and cell C with exact overlap
    area a_pC (``_disc_patch``, the same as ``disc_rectangle_area``), the weight
    w_pC = m_p a_pC / (π r_p²) is added: area_sum += a_pC, mass_sum += w_pC,
    momentum_x_sum += w_pC u_x, and, with ``moments``, momentum_z_sum += w_pC u_z and
    momentum_αβ_sum += w_pC u_α u_β (without, those four arrays are not touched and may be
    empty). On a periodic domain the disc is wrapped and its images at ±period are cut too.
    """
    nx = x_edges.shape[0] - 1
    nz = z_edges.shape[0] - 1
    x_min = x_edges[0]
    if positions.shape[0] == 0:
        return
    x_nodes = _patch_scratch(radii, x_edges)
    z_nodes = _patch_scratch(radii, z_edges)
    x_per_width = _per_width(x_edges)
    z_per_width = _per_width(z_edges)
    xs = np.empty(x_nodes)
    p_x = np.empty(x_nodes)
    corners = np.empty((z_nodes, x_nodes))
    patch = np.empty((z_nodes, x_nodes))
    for p in range(positions.shape[0]):
        r = radii[p]
        cz = positions[p, 1]
        mass_per_area = masses[p] / (math.pi * r * r)
        ux = velocities[p, 0]
        uz = velocities[p, 1]
        kz0 = max(_edges_below(z_edges, cz - r, True, z_per_width) - 1, 0)
        kz1 = min(_edges_below(z_edges, cz + r, False, z_per_width), nz)
        if kz0 >= kz1:
            continue
        centre_x = _wrap(positions[p, 0], x_min, period)
        n_images = 3 if period > 0.0 else 1
        for image in range(n_images):
            cx = centre_x + (image - 1) * period if period > 0.0 else centre_x
            kx0 = max(_edges_below(x_edges, cx - r, True, x_per_width) - 1, 0)
            kx1 = min(_edges_below(x_edges, cx + r, False, x_per_width), nx)
            if kx0 >= kx1:
                continue
            _disc_patch(cx, cz, r, x_edges, z_edges, kx0, kx1, kz0, kz1, xs, p_x, corners, patch)
            for kz in range(kz0, kz1):
                for kx in range(kx0, kx1):
                    a = patch[kz - kz0, kx - kx0]
                    if a <= 0.0:
                        continue
                    w = mass_per_area * a
                    area_sum[kz, kx] += a
                    mass_sum[kz, kx] += w
                    momentum_x_sum[kz, kx] += w * ux
                    if moments:
                        momentum_z_sum[kz, kx] += w * uz
                        momentum_xx_sum[kz, kx] += w * ux * ux
                        momentum_zz_sum[kz, kx] += w * uz * uz
                        momentum_xz_sum[kz, kx] += w * ux * uz


@njit
def _add_edge_crossings(edges, per_width, shift, start, step, t_buffer, n):
    """Append to t_buffer the parameters t ∈ (0, 1) where start + t·step crosses edges + shift."""
    if step == 0.0:
        return n
    lo = min(start, start + step) - shift
    hi = max(start, start + step) - shift
    k0 = _edges_below(edges, lo, True, per_width)
    k1 = _edges_below(edges, hi, False, per_width)
    for k in range(k0, k1):
        t_buffer[n] = (edges[k] + shift - start) / step
        n += 1
    return n


@njit
def deposit_contacts(
    positions,
    contact_i,
    normal,
    normal_force,
    tangential_force,
    branch,
    x_edges,
    z_edges,
    period,
    stress_xx_sum,
    stress_zz_sum,
    stress_xz_sum,
):
    """Add one sample's contact virials, spread along their branch segments, to the per-cell sums.

    For contact c on grain i (force on i F = −f_n n + f_t t with t = (−n_z, n_x), branch b
    from i's centre to j's centre, or to the contact point on a wall) the compressive-positive
    virial V = −F ⊗ b is shared among the cells the segment [x_i, x_i + b] crosses, in
    proportion to the length λ_cC/|b| of the segment inside each cell:
    stress_αβ_sum[C] += −F_α b_β λ_cC/|b| for (α, β) = (x, x), (z, z), (x, z). Dividing by the
    cell area afterwards gives N m⁻¹. Parts of a segment outside an open grid are dropped; on
    a periodic domain the segment is followed across the boundary.
    """
    nx = x_edges.shape[0] - 1
    nz = z_edges.shape[0] - 1
    x_min = x_edges[0]
    x_per_width = _per_width(x_edges)
    z_per_width = _per_width(z_edges)
    # crossings: each edge at most once per image (three images when periodic), plus the ends
    t_buffer = np.empty(3 * (nx + 1) + (nz + 1) + 2)
    n_images = 3 if period > 0.0 else 1
    for c in range(contact_i.shape[0]):
        p = contact_i[c]
        nxc = normal[c, 0]
        nzc = normal[c, 1]
        force_x = -normal_force[c] * nxc - tangential_force[c] * nzc
        force_z = -normal_force[c] * nzc + tangential_force[c] * nxc
        bx = branch[c, 0]
        bz = branch[c, 1]
        virial_xx = -force_x * bx
        virial_zz = -force_z * bz
        virial_xz = -force_x * bz
        start_x = _wrap(positions[p, 0], x_min, period)
        start_z = positions[p, 1]
        n = 0
        t_buffer[n] = 0.0
        n += 1
        for image in range(n_images):
            shift = (image - 1) * period if period > 0.0 else 0.0
            n = _add_edge_crossings(x_edges, x_per_width, shift, start_x, bx, t_buffer, n)
        n = _add_edge_crossings(z_edges, z_per_width, 0.0, start_z, bz, t_buffer, n)
        t_buffer[n] = 1.0
        n += 1
        _sort_head(t_buffer, n)
        for k in range(n - 1):
            fraction = t_buffer[k + 1] - t_buffer[k]
            if fraction <= 0.0:
                continue
            t_mid = 0.5 * (t_buffer[k] + t_buffer[k + 1])
            kx = _cell_index(x_edges, _wrap(start_x + t_mid * bx, x_min, period), x_per_width)
            kz = _cell_index(z_edges, start_z + t_mid * bz, z_per_width)
            if kx < 0 or kz < 0:
                continue
            stress_xx_sum[kz, kx] += virial_xx * fraction
            stress_zz_sum[kz, kx] += virial_zz * fraction
            stress_xz_sum[kz, kx] += virial_xz * fraction


@njit
def deposit_bed_forces(
    positions,
    contact_i,
    contact_wall,
    normal,
    normal_force,
    tangential_force,
    branch,
    bed_wall,
    x_edges,
    period,
    normal_sum,
    shear_sum,
):
    """Add the forces the grains exert on the bed wall to the per-column sums (nx,).

    For a contact with wall index ``bed_wall``, the force on the grain is F = −f_n n + f_t t;
    the grain pushes the bed with −F. Binned by the contact point's x (x_i + b_x):
    normal_sum += F_z (the bed's normal is +z, so this is ≥ 0 for a pressing grain) and
    shear_sum += −F_x (positive downslope).
    """
    x_min = x_edges[0]
    x_per_width = _per_width(x_edges)
    for c in range(contact_i.shape[0]):
        if contact_wall[c] != bed_wall:
            continue
        p = contact_i[c]
        kx = _cell_index(x_edges, _wrap(positions[p, 0] + branch[c, 0], x_min, period), x_per_width)
        if kx < 0:
            continue
        nxc = normal[c, 0]
        nzc = normal[c, 1]
        force_x = -normal_force[c] * nxc - tangential_force[c] * nzc
        force_z = -normal_force[c] * nzc + tangential_force[c] * nxc
        normal_sum[kx] += force_z
        shear_sum[kx] += -force_x
