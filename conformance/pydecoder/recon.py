"""The float32 reconstruction arithmetic of spec/reconstruction.md, transcribed operation by
operation: every value is a NumPy float32 (scalar or array), element-wise operations in the order
written, no fused operations, Python floats never mixed in."""

import numpy as np

F32 = np.float32
H = np.array([0x3F3504F3], dtype=np.uint32).view(np.float32)[0]
S = np.array([0x3835065D], dtype=np.uint32).view(np.float32)[0]
ONE = F32(1)
ZERO = F32(0)
TWO = F32(2)


def f32(x):
    return np.asarray(x, dtype=np.float32)


def dequantize(codes):
    """Section 1.1: 47-bit smallest-three codes (uint64[B]) -> quaternions float32[B, 4]."""
    codes = codes.astype(np.uint64)
    i = (codes >> np.uint64(45)) & np.uint64(3)
    k = [(codes >> np.uint64(sh)) & np.uint64(0x7FFF) for sh in (30, 15, 0)]
    c = [f32(kj.astype(np.float32)) * S - H for kj in k]
    s = (c[0] * c[0] + c[1] * c[1]) + c[2] * c[2]
    one_minus = ONE - s
    d = np.where(one_minus > ZERO, np.sqrt(np.maximum(one_minus, ZERO)), ZERO).astype(np.float32)
    q = np.zeros((len(codes), 4), dtype=np.float32)
    for b in range(len(codes)):
        drop = int(i[b])
        kept = [x for x in range(4) if x != drop]
        q[b, drop] = d[b]
        for j, x in enumerate(kept):
            q[b, x] = c[j][b]
    return q


def normalize(q):
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    n = np.sqrt(((w * w + x * x) + y * y) + z * z)
    return np.stack([w / n, x / n, y / n, z / n], axis=1).astype(np.float32)


def _weight(s, m):
    c = [s]
    s2 = s * s
    for i in range(1, 24):
        fi = F32(i)
        c.append(c[i - 1] * ((s2 - fi * fi) / (fi * (TWO * fi + ONE))))
    acc = c[23]
    for i in range(22, -1, -1):
        acc = acc * m + c[i]
    return acc


def slerp(a, b, t):
    """Section 1.2 for arrays of quaternions a, b (float32[B, 4]) and a float32 scalar t."""
    a = a.astype(np.float32)
    b = b.astype(np.float32).copy()
    d = ((a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]) + a[:, 2] * b[:, 2]) + a[:, 3] * b[:, 3]
    neg = d < ZERO
    b[neg] = -b[neg]
    d = np.where(neg, -d, d).astype(np.float32)
    d = np.where(d > ONE, ONE, d).astype(np.float32)
    m = d - ONE
    t_arr = np.full(len(a), t, dtype=np.float32)
    wa = _weight(ONE - t_arr, m)
    wb = _weight(t_arr, m)
    r = np.stack([wa * a[:, j] + wb * b[:, j] for j in range(4)], axis=1).astype(np.float32)
    return normalize(r)


def bone_matrices(q, t, c):
    """Section 2: q float32[B,4], t float32[B,3], pivots c float32[B,3] -> float32[B,3,4]."""
    w, x, y, z = (q[:, j] for j in range(4))
    x2 = x + x
    y2 = y + y
    z2 = z + z
    xx = x * x2
    xy = x * y2
    xz = x * z2
    yy = y * y2
    yz = y * z2
    zz = z * z2
    wx = w * x2
    wy = w * y2
    wz = w * z2
    R = np.empty((len(q), 3, 3), dtype=np.float32)
    R[:, 0, 0] = ONE - (yy + zz)
    R[:, 0, 1] = xy - wz
    R[:, 0, 2] = xz + wy
    R[:, 1, 0] = xy + wz
    R[:, 1, 1] = ONE - (xx + zz)
    R[:, 1, 2] = yz - wx
    R[:, 2, 0] = xz - wy
    R[:, 2, 1] = yz + wx
    R[:, 2, 2] = ONE - (xx + yy)
    M = np.empty((len(q), 3, 4), dtype=np.float32)
    M[:, :, :3] = R
    for r in range(3):
        M[:, r, 3] = (c[:, r] + t[:, r]) - ((R[:, r, 0] * c[:, 0] + R[:, r, 1] * c[:, 1])
                                            + R[:, r, 2] * c[:, 2])
    return M


def skin(M, rest, ids, weights):
    """Section 2 skinning: rest float32[V,3], ids int[V,4], weights uint[V,4]."""
    x, y, z = rest[:, 0], rest[:, 1], rest[:, 2]
    scale = F32(2.0 ** -15)
    acc = None
    for k in range(4):
        wk = weights[:, k].astype(np.float32) * scale
        Mb = M[ids[:, k]]
        P = np.stack([((Mb[:, r, 0] * x + Mb[:, r, 1] * y) + Mb[:, r, 2] * z) + Mb[:, r, 3]
                      for r in range(3)], axis=1)
        term = wk[:, None] * P
        acc = term if k == 0 else acc + term
    return acc.astype(np.float32)


def weld_classes(rest):
    """weld[v] = smallest u whose rest position has v's three float32 bit patterns."""
    bits = np.ascontiguousarray(rest.astype(np.float32)).view(np.uint32).reshape(-1, 3)
    _, first, inverse = np.unique(bits, axis=0, return_index=True, return_inverse=True)
    return first[inverse.reshape(-1)]


def normals(P, triangles, weld):
    """Section 4 normals of positions P."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    e1 = P[b] - P[a]
    e2 = P[c] - P[a]
    n = np.stack([e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1],
                  e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2],
                  e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]], axis=1).astype(np.float32)
    N = np.zeros_like(P, dtype=np.float32)
    # in triangle order, a then b then c: ufunc.at applies the additions sequentially in order
    order = np.stack([weld[a], weld[b], weld[c]], axis=1).reshape(-1)
    np.add.at(N, order, np.repeat(n, 3, axis=0))
    l = (N[:, 0] * N[:, 0] + N[:, 1] * N[:, 1]) + N[:, 2] * N[:, 2]
    ok = (l > ZERO) & np.isfinite(l)
    with np.errstate(invalid="ignore", divide="ignore"):
        sq = np.sqrt(l)
        nu = np.stack([N[:, j] / sq for j in range(3)], axis=1)
    nu = np.where(ok[:, None], nu, ZERO).astype(np.float32)
    return nu[weld]


def displace(P, r, h, normal):
    d = r.astype(np.float32) * h
    return np.stack([P[:, j] + d * normal[:, j] for j in range(3)], axis=1).astype(np.float32)


def interpolate(qa, ta, qb, tb, i, a, b):
    """Section 3."""
    t = F32(i - a) / F32(b - a)
    s = ONE - t
    q = slerp(qa, qb, t)
    T = np.stack([s * ta[:, j] + t * tb[:, j] for j in range(3)], axis=1).astype(np.float32)
    return q, T


# --- spec/t3dv-format-2.md section 4: the derived rest ------------------------------------------
def lower_neighbours(triangles, V):
    """Step 3: L(v), the vertices u < v that are corners of a triangle that also has v as a
    corner, each once, as CSR arrays (start int64[V + 1], lower int64[...]): L(v) is
    lower[start[v]:start[v + 1]]."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    pairs = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [0, 2]]])
    hi = pairs.max(axis=1)
    lo = pairs.min(axis=1)
    keep = lo < hi  # a triangle's repeated corner is not a neighbour of itself
    key = np.unique(hi[keep] * np.int64(V) + lo[keep])  # sorted by v, then u; each pair once
    v, u = key // V, key % V
    start = np.zeros(V + 1, dtype=np.int64)
    np.cumsum(np.bincount(v, minlength=V), out=start[1:])
    return start, u


def derived_codes(start, lower, d, bound=1 << 24):
    """Step 4's integers: code[v][c] = p + d[v][c] with p = floor((2*sum + n) / (2*n)) over L(v)
    (0 when L(v) is empty), v in increasing order, exact (Python integers). Returns (codes
    int64[V, 3], None), or (None, (v, c, code)) at the first code with |code| > bound."""
    V = len(d)
    st = start.tolist()
    lo = lower.tolist()
    dd = d.tolist()
    code = [None] * V
    for v in range(V):
        a, b = st[v], st[v + 1]
        n = b - a
        dv = dd[v]
        if n == 0:
            cv = dv
        else:
            cv = []
            for c in range(3):
                s = 0
                for j in range(a, b):
                    s += code[lo[j]][c]
                cv.append((2 * s + n) // (2 * n) + dv[c])  # // floors toward -infinity
        for c in range(3):
            if abs(cv[c]) > bound:
                return None, (v, c, cv[c])
        code[v] = cv
    return np.array(code, dtype=np.int64).reshape(V, 3), None


def derived_rest(S, codes, step):
    """Step 4's float32: R_k[v][c] = S[v][c] + float(code[v][c]) * step (|code| <= 2^24, so the
    conversion is exact), a float32 product, then a float32 sum."""
    return (S.astype(np.float32) + codes.astype(np.float32) * F32(step)).astype(np.float32)
