"""The drive's observer and its tables written once: kernels that
:class:`~antisway.control.runtime.RuntimeController` runs (compiled by numba, or as they
read) and :mod:`antisway.export.one_source` prints as C and as Structured Text.

The observer is a Kalman filter on the design's sampled model with the wind force as a
random-walk state. Its covariance is a flat array, row after row (``p[a * ma + b]``), and
so are the design's tables: ``phi_t[(i * ma + a) * ma + b]`` is ``Phi[i][a][b]`` of table
rope ``i``.
"""

__all__ = ["table_interval", "blend", "tables_at", "kf_predict", "kf_update", "kf_trolley",
           "nominal_step"]


def table_interval(rope: float, ropes: list[float], points: int, weight: list[float]) -> int:
    """The interval of the rope table holding ``rope``: its left point, held at the ends.

    Parameters
    ----------
    rope : float
        m.
    ropes : list of float, shape (points,)
        The table's ropes, ascending, m.
    points : int
    weight : list of float, shape (1,)
        Set to the weight of the interval's right point, in [0, 1] (0 for one rope).

    Returns
    -------
    int
        The left point, in [0, max(points - 2, 0)].
    """
    i = 0
    w = 0.0
    if points > 1:
        for j in range(1, points - 1):
            if ropes[j] <= rope:
                i = j
        w = (rope - ropes[i]) / (ropes[i + 1] - ropes[i])
        if w < 0.0:
            w = 0.0
        elif w > 1.0:
            w = 1.0
    weight[0] = w
    return i


def blend(points: int, i: int, w: float, size: int, table: list[float], out: list[float]) -> None:
    """``out`` as rows ``i`` and ``i + 1`` of ``table`` weighted ``1 - w`` and ``w``.

    Parameters
    ----------
    points : int
        The table's rows (1: row 0 is copied).
    i : int
        The left row.
    w : float
        The right row's weight.
    size : int
        A row's length.
    table : list of float, shape (points * size,)
    out : list of float, shape (size,)
    """
    for a in range(size):
        if points == 1:
            out[a] = table[a]
        else:
            out[a] = table[i * size + a] * (1.0 - w) + table[(i + 1) * size + a] * w


def tables_at(rope: float, ropes: list[float], points: int, ma: int, nl: int,
              phi_t: list[float], gam_t: list[float], k_t: list[float], eq_t: list[float],
              sway_t: list[float], load_t: list[float], qd_t: list[float],
              phi: list[float], gam: list[float], k: list[float], eq: list[float],
              sway: list[float], load: list[float], qd: list[float],
              weight: list[float]) -> int:
    """The design's tables at a rope length, linear between the table's ropes.

    Parameters
    ----------
    rope : float
        m.
    ropes : list of float, shape (points,)
        The table's ropes, ascending, m.
    points, ma, nl : int
        Table ropes, the observer's states (the model's and the force) and the links.
    phi_t, gam_t, k_t, eq_t, sway_t, load_t, qd_t : list of float
        Each table rope's sampled model (ma x ma), its input column (ma), the LQR's gain
        (ma - 1), the states per newton at rest (ma - 1), the sway sensor's and the load's
        arms on the link angles (nl) and the process noise (ma x ma), rope after rope.
    phi, gam, k, eq, sway, load, qd : list of float
        Set to those at ``rope``.
    weight : list of float, shape (1,)
        Set to the weight of the interval's right point.

    Returns
    -------
    int
        The interval's left point.
    """
    i = table_interval(rope, ropes, points, weight)
    w = weight[0]
    blend(points, i, w, ma * ma, phi_t, phi)
    blend(points, i, w, ma, gam_t, gam)
    blend(points, i, w, ma - 1, k_t, k)
    blend(points, i, w, ma - 1, eq_t, eq)
    blend(points, i, w, nl, sway_t, sway)
    blend(points, i, w, nl, load_t, load)
    blend(points, i, w, ma * ma, qd_t, qd)
    return i


def kf_predict(ma: int, z: list[float], p: list[float], phi: list[float], gam: list[float],
               qd: list[float], alpha: float, z1: list[float], tmp: list[float],
               p1: list[float]) -> None:
    """The observer's state and covariance one sample on: ``z = phi z + gam alpha``,
    ``p = phi p phi' + qd``, made symmetric.

    Parameters
    ----------
    ma : int
        States.
    z : list of float, shape (ma,)
    p : list of float, shape (ma * ma,)
        Row after row.
    phi, gam, qd : list of float
        The sampled model (ma x ma), its input column (ma) and the process noise (ma x ma).
    alpha : float
        The trolley's acceleration over the sample, m/s^2.
    z1, tmp, p1 : list of float
        Work space (ma, ma * ma, ma * ma).
    """
    for a in range(ma):
        acc = 0.0
        for b in range(ma):
            acc += phi[a * ma + b] * z[b]
        z1[a] = acc + gam[a] * alpha
    for a in range(ma):
        for b in range(ma):
            acc = 0.0
            for c in range(ma):
                acc += phi[a * ma + c] * p[c * ma + b]
            tmp[a * ma + b] = acc
    for a in range(ma):
        for b in range(ma):
            acc = 0.0
            for c in range(ma):
                acc += tmp[a * ma + c] * phi[b * ma + c]
            p1[a * ma + b] = acc + qd[a * ma + b]
    for a in range(ma):
        z[a] = z1[a]
        for b in range(ma):
            p[a * ma + b] = 0.5 * (p1[a * ma + b] + p1[b * ma + a])


def kf_update(ma: int, z: list[float], p: list[float], row: list[float], y: float,
              noise: float, ph: list[float]) -> None:
    """The observer updated with one measurement ``y`` of ``row . z``.

    Parameters
    ----------
    ma : int
        States.
    z : list of float, shape (ma,)
    p : list of float, shape (ma * ma,)
        Row after row.
    row : list of float, shape (ma,)
        What the sensor reads of the state.
    y : float
        The reading.
    noise : float
        Its noise's variance.
    ph : list of float, shape (ma,)
        Work space.
    """
    for a in range(ma):
        acc = 0.0
        for b in range(ma):
            acc += p[a * ma + b] * row[b]
        ph[a] = acc
    sv = 0.0
    for a in range(ma):
        sv += row[a] * ph[a]
    sv += noise
    inn = 0.0
    for a in range(ma):
        inn += row[a] * z[a]
    inn = y - inn
    for a in range(ma):
        z[a] += ph[a] / sv * inn
    for a in range(ma):
        for b in range(ma):
            p[a * ma + b] -= ph[a] / sv * ph[b]


def kf_trolley(ma: int, xi: int, z: list[float], p: list[float], y: float, noise: float,
               valid: bool, row: list[float], ph: list[float]) -> None:
    """The observer updated with a trolley reading ``y`` m, if it is ``valid``.

    Parameters
    ----------
    ma, xi : int
        States, and the trolley's.
    z : list of float, shape (ma,)
    p : list of float, shape (ma * ma,)
        Row after row.
    y : float
        m.
    noise : float
        The encoder's noise variance, m^2.
    valid : bool
        The reading is good (else nothing changes).
    row, ph : list of float, shape (ma,)
        Work space.
    """
    if valid:
        for a in range(ma):
            row[a] = 0.0
        row[xi] = 1.0
        kf_update(ma, z, p, row, y, noise, ph)


def nominal_step(m: int, ma: int, phi: list[float], gam: list[float], zn: list[float],
                 u: float, acting: bool, calm: bool, held: list[int], zn1: list[float]) -> None:
    """The nominal chain (what the commands other than the regulator's do to the chain in
    still air) one sample on, or at rest.

    It rests while the regulator acts, and from when the regulator hands back until the
    load is judged calm: the make-up that follows a hand-back (the brake of the speed the
    regulator leaves, the few millimetres to the target) is the regulator's own motion, and
    a chain taken at rest under it would swing where the real one, moving with that speed,
    does not (a phantom of a few centimetres that started the regulator again on a calm
    load); the frames are judged as they are until then.

    Parameters
    ----------
    m, ma : int
        The model's states, and the observer's (``phi``'s rows).
    phi, gam : list of float
        The sampled model (ma x ma, its first m rows and columns taken) and its input
        column (ma).
    zn : list of float, shape (m,)
        The nominal state, one sample on.
    u : float
        The trolley's acceleration not the regulator's, m/s^2.
    acting, calm : bool
        The regulator owns the swing; the load is still (a period of frames judged below
        the hand-back level).
    held : list of int, shape (1,)
        Kept here: 1 from when the regulator acts (the sample it hands back on is judged
        calm), 2 from the first sample after that is not, 0 from the next calm one.
    zn1 : list of float, shape (m,)
        Work space.
    """
    if acting:
        held[0] = 1
    elif not calm and held[0] == 1:
        held[0] = 2  # handed back, and the load not yet judged calm since
    elif calm and held[0] == 2:
        held[0] = 0
    for a in range(m):
        acc = 0.0
        for b in range(m):
            acc += phi[a * ma + b] * zn[b]
        zn1[a] = acc + gam[a] * u
    for a in range(m):
        zn[a] = zn1[a]
        if acting or calm or held[0] > 0:
            zn[a] = 0.0
