"""The mutant list: variants of the Python decoder (conformance/pydecoder/), each breaking one
normative rule of spec/ in a plausible way. The conformance suite must fail every one of them on
its default check frames (conformance/mutants/run prints the score, caught / mutants).

Each mutant names the rule it breaks (document, section and the sentence, quoted) and is one of:
- an edit of the decoder's source: (module, old text, new text), the old text occurring exactly
  once (so a changed decoder makes the harness fail loudly instead of testing nothing);
- a replacement of one function (a plausible misreading written out in full).
`only` is the regular expression of the manifest entries that are expected to catch it (the run
is restricted to them; the whole suite is a superset)."""

import numpy as np

REC = "spec/reconstruction.md"
FMT = "spec/t3dv-format.md"
DIC = "spec/dictionary.md"
FMT2 = "spec/t3dv-format-2.md"


class Mutant:
    def __init__(self, name, doc, section, quote, how, only, edits=(), replace=None):
        self.name = name
        self.doc = doc
        self.section = section
        self.quote = quote
        self.how = how
        self.only = only
        self.edits = list(edits)  # (module, old, new)
        self.replace = replace  # function(modules) applying a replacement


# --- replacements written out in full ---------------------------------------------------------
def _slerp_sin_f64(m):
    """Slerp weights as float64 sin ratios rounded to float32 (lerp when sin theta is tiny)."""
    recon = m["recon"]
    F32 = np.float32

    def slerp(a, b, t):
        a = a.astype(np.float32)
        b = b.astype(np.float32).copy()
        d = ((a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]) + a[:, 2] * b[:, 2]) + a[:, 3] * b[:, 3]
        neg = d < F32(0)
        b[neg] = -b[neg]
        d = np.where(neg, -d, d).astype(np.float32)
        d = np.where(d > F32(1), F32(1), d).astype(np.float32)
        th = np.arccos(d.astype(np.float64))
        st = np.sin(th)
        t64 = float(t)
        small = st < 1e-6
        with np.errstate(invalid="ignore", divide="ignore"):
            wa = np.where(small, 1 - t64, np.sin((1 - t64) * th) / st).astype(np.float32)
            wb = np.where(small, t64, np.sin(t64 * th) / st).astype(np.float32)
        r = np.stack([wa * a[:, j] + wb * b[:, j] for j in range(4)], axis=1).astype(np.float32)
        return recon.normalize(r)

    recon.slerp = slerp


def _weight_power_sum(m):
    """The series summed term by term with powers of m instead of Horner's scheme."""
    recon = m["recon"]
    F32 = np.float32

    def weight(s, mm):
        c = [s]
        s2 = s * s
        for i in range(1, 24):
            fi = F32(i)
            c.append(c[i - 1] * ((s2 - fi * fi) / (fi * (F32(2) * fi + F32(1)))))
        acc = c[0]
        p = np.ones_like(mm)
        for i in range(1, 24):
            p = p * mm
            acc = acc + c[i] * p
        return acc

    recon._weight = weight


def _skin_skip_zero(m):
    """Skinning that evaluates only the slots with a non-zero weight."""
    recon = m["recon"]

    def skin(M, rest, ids, weights):
        x, y, z = rest[:, 0], rest[:, 1], rest[:, 2]
        scale = np.float32(2.0 ** -15)
        acc = np.full((len(rest), 3), np.nan, dtype=np.float32)
        started = np.zeros(len(rest), dtype=bool)
        for k in range(4):
            wk = weights[:, k].astype(np.float32) * scale
            Mb = M[ids[:, k]]
            P = np.stack([((Mb[:, r, 0] * x + Mb[:, r, 1] * y) + Mb[:, r, 2] * z) + Mb[:, r, 3]
                          for r in range(3)], axis=1)
            term = (wk[:, None] * P).astype(np.float32)
            use = weights[:, k] != 0
            first = use & ~started
            more = use & started
            acc[first] = term[first]
            acc[more] = (acc[more] + term[more]).astype(np.float32)
            started |= use
        return acc

    recon.skin = skin


def _skin_blend_matrices(m):
    """Linear blend skinning that blends the four bone matrices, then applies the blend."""
    recon = m["recon"]

    def skin(M, rest, ids, weights):
        scale = np.float32(2.0 ** -15)
        B = None
        for k in range(4):
            wk = weights[:, k].astype(np.float32) * scale
            term = (wk[:, None, None] * M[ids[:, k]]).astype(np.float32)
            B = term if k == 0 else (B + term).astype(np.float32)
        x, y, z = rest[:, 0], rest[:, 1], rest[:, 2]
        return np.stack([((B[:, r, 0] * x + B[:, r, 1] * y) + B[:, r, 2] * z) + B[:, r, 3]
                         for r in range(3)], axis=1).astype(np.float32)

    recon.skin = skin


def _skin_f64(m):
    """Skinning in float64, rounded to float32 at the end."""
    recon = m["recon"]

    def skin(M, rest, ids, weights):
        M = M.astype(np.float64)
        r64 = rest.astype(np.float64)
        acc = np.zeros((len(rest), 3))
        for k in range(4):
            wk = weights[:, k].astype(np.float64) / 32768.0
            Mb = M[ids[:, k]]
            P = np.stack([Mb[:, r, 0] * r64[:, 0] + Mb[:, r, 1] * r64[:, 1] + Mb[:, r, 2]
                          * r64[:, 2] + Mb[:, r, 3] for r in range(3)], axis=1)
            acc = acc + wk[:, None] * P
        return acc.astype(np.float32)

    recon.skin = skin


def _skin_direct(m):
    """Each bone applied as p' = R (p - c) + (c + t), per vertex, instead of the 3x4 matrix."""
    recon = m["recon"]
    orig = recon.bone_matrices
    state = {}

    def bone_matrices(q, t, c):
        M = orig(q, t, c)
        state["c"], state["t"] = c.astype(np.float32), t.astype(np.float32)
        return M

    def skin(M, rest, ids, weights):
        c, t = state["c"], state["t"]
        scale = np.float32(2.0 ** -15)
        acc = None
        for k in range(4):
            wk = weights[:, k].astype(np.float32) * scale
            b = ids[:, k]
            R = M[b][:, :, :3]
            p = (rest - c[b]).astype(np.float32)
            P = np.stack([((R[:, r, 0] * p[:, 0] + R[:, r, 1] * p[:, 1]) + R[:, r, 2] * p[:, 2])
                          + (c[b][:, r] + t[b][:, r]) for r in range(3)], axis=1)
            term = wk[:, None] * P
            acc = term if k == 0 else acc + term
        return acc.astype(np.float32)

    recon.bone_matrices = bone_matrices
    recon.skin = skin


def _normals_f64(m):
    """Vertex normals accumulated with np.bincount (float64 sums), rounded to float32."""
    recon = m["recon"]

    def normals(P, triangles, weld):
        a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
        e1 = P[b] - P[a]
        e2 = P[c] - P[a]
        n = np.stack([e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1],
                      e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2],
                      e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]], axis=1).astype(np.float32)
        order = np.stack([weld[a], weld[b], weld[c]], axis=1).reshape(-1)
        rep = np.repeat(n, 3, axis=0)
        N = np.stack([np.bincount(order, rep[:, j], minlength=len(P)) for j in range(3)],
                     axis=1).astype(np.float32)
        l = (N[:, 0] * N[:, 0] + N[:, 1] * N[:, 1]) + N[:, 2] * N[:, 2]
        ok = (l > 0) & np.isfinite(l)
        with np.errstate(invalid="ignore", divide="ignore"):
            sq = np.sqrt(l)
            nu = np.stack([N[:, j] / sq for j in range(3)], axis=1)
        return np.where(ok[:, None], nu, np.float32(0)).astype(np.float32)[weld]

    recon.normals = normals


def _normals_rest(m):
    """The displacement uses the keyframe's rest normals instead of the skinned ones."""
    recon = m["recon"]
    orig = recon.normals
    holder = {}
    orig_skin = recon.skin

    def skin(M, rest, ids, weights):
        holder["rest"] = rest
        return orig_skin(M, rest, ids, weights)

    def normals(P, triangles, weld):
        return orig(holder.get("rest", P), triangles, weld)

    recon.skin = skin
    recon.normals = normals


def _residual_float_chain(m):
    """A predicted residual applied as float displacements summed record by record."""
    dec = m["decoder"]
    recon = m["recon"]
    chunks = m["chunks"]
    orig = dec.Decoder.residual
    orig_displace = recon.displace

    def residual(self, i, kf):
        res = orig(self, i, kf)
        if res is None:
            return None
        step, own = res[1], res[2]
        vals = []
        j = i
        while True:
            kind, h, base, values, sub = chunks.parse_resd(self.f, j, self.f.record(j, 1),
                                                           kf.vertex_count, 3 * len(kf.triangles))
            vals.append(values)
            if kind == 0:
                break
            j = base
        d = None
        for v in reversed(vals):
            x = (v.astype(np.float32) * step).astype(np.float32)
            d = x if d is None else (d + x).astype(np.float32)
        return ("float", d), step, own

    def displace(P, r, h, normal):
        if not isinstance(r, tuple):
            return orig_displace(P, r, h, normal)
        d = r[1]
        return np.stack([P[:, j] + d * normal[:, j] for j in range(3)], axis=1).astype(
            np.float32)

    dec.Decoder.residual = residual
    recon.displace = displace


def _subdiv_sorted_edges(m):
    """New vertices numbered in sorted edge order (np.unique) instead of first-visit order."""
    sub = m["subdivision"]
    orig = sub.topology

    def topology(triangles, weld):
        st = orig(triangles, weld)
        order = np.lexsort((st.edges[:, 1], st.edges[:, 0]))
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        st.edges = st.edges[order]
        st.midpoint_of = st.midpoint_of[order]
        V = st.V
        t = st.triangles.astype(np.int64)
        new = t >= V
        t[new] = V + rank[t[new] - V]
        st.triangles = t.astype(triangles.dtype)
        return st

    sub.topology = topology


def _subdiv_sorted_midpoints(m):
    """Midpoint values assigned to weld edges in sorted order instead of first-visit order."""
    sub = m["subdivision"]
    orig = sub.topology

    def topology(triangles, weld):
        st = orig(triangles, weld)
        order = np.lexsort((st.weld_edges[:, 1], st.weld_edges[:, 0]))
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        st.weld_edges = st.weld_edges[order]
        st.midpoint_of = rank[st.midpoint_of]
        return st

    sub.topology = topology


def _subdiv_mid_from_edge(m):
    """Midpoints computed from each edge's own endpoints instead of its weld roots."""
    sub = m["subdivision"]

    def positions(st, P, n, r, h):
        a, b = st.edges[:, 0], st.edges[:, 1]
        e = st.midpoint_of
        mm = [(P[a, j] + P[b, j]) * sub.HALF for j in range(3)]
        s = [n[a, j] + n[b, j] for j in range(3)]
        l = (s[0] * s[0] + s[1] * s[1]) + s[2] * s[2]
        ok = (l > 0) & np.isfinite(l)
        with np.errstate(invalid="ignore", divide="ignore"):
            sq = np.sqrt(l)
            d = [np.where(ok, s[j] / sq, np.float32(0)).astype(np.float32) for j in range(3)]
        dist = r.astype(np.float32)[e] * h
        Q = np.stack([mm[j] + dist * d[j] for j in range(3)], axis=1).astype(np.float32)
        return np.concatenate([P.astype(np.float32), Q]).astype(np.float32)

    sub.positions = positions


def _subdiv_uv_roots(m):
    """UVs of new vertices from the weld roots' UVs instead of the edge's own endpoints."""
    sub = m["subdivision"]

    def uvs(st, uv):
        a, b = st.weld_edges[st.midpoint_of, 0], st.weld_edges[st.midpoint_of, 1]
        mid = np.stack([(uv[a, j] + uv[b, j]) * sub.HALF for j in range(2)], axis=1)
        return np.concatenate([uv.astype(np.float32), mid.astype(np.float32)])

    sub.uvs = uvs


def _subdiv_dir_displaced(m):
    """The midpoint direction from the normals of the displaced positions."""
    dec = m["decoder"]
    recon = m["recon"]
    sub = m["subdivision"]
    orig = sub.positions
    holder = {}
    orig_frame = dec.Decoder.frame

    def frame(self, i):
        holder["kf"] = self.keyframe(self._entry_keyframe(i))
        return orig_frame(self, i)

    def positions(st, P, n, r, h):
        kf = holder["kf"]
        weld = recon.weld_classes(kf.positions)
        return orig(st, P, recon.normals(P, kf.triangles, weld), r, h)

    dec.Decoder.frame = frame
    sub.positions = positions


def _no_uvs_zero(m):
    """A keyframe without texture coordinates output with UVs (0, 0)."""
    td = m["t3dv_decode"]
    orig = td.write_ply

    def write_ply(path, P, uvs, tris):
        if uvs is None:
            uvs = np.zeros((len(P), 2), dtype=np.float32)
        return orig(path, P, uvs, tris)

    td.write_ply = write_ply


def _split_first_chunk(m):
    """A record read from the first chunk of its slot's type whatever chunk the index names."""
    container = m["container"]

    def record(self, frame, slot):
        r = self.frames[frame]["rec"][slot]
        if int(r["chunk"]) == container.NONE:
            return None
        c = self.chunks[int(r["chunk"])]
        c = next(x for x in self.chunks if x.type == c.type)
        start = c.payload_offset + int(r["offset"])
        b = self.data[start:start + int(r["bytes"])]
        return b, start

    container.File.record = record


def _interp_recursive(m):
    """An interpolation anchor whose record is itself interpolated is resolved recursively."""
    dec = m["decoder"]

    def transforms(self, i, kf):
        bones = len(kf.pivots)
        x = self._stored(i, bones)
        if x[0] == "stored":
            return x[1], x[2]
        _, a, b = x
        qa, ta = transforms(self, a, kf)
        qb, tb = transforms(self, b, kf)
        return m["recon"].interpolate(qa, ta, qb, tb, i, a, b)

    dec.Decoder.transforms = transforms


def _normals_before_displacement(m):
    """Output normals of a residual frame without subdivision taken from the skinned positions
    (the ones the displacement used) instead of the final positions."""
    recon = m["recon"]
    orig = recon.displace
    recon.SKINNED = {}

    def displace(P, r, h, normal):
        recon.SKINNED["P"] = P
        return orig(P, r, h, normal)

    recon.displace = displace


# --- format 2.0 (t3dv-format-2.md): replacements ------------------------------------------------
def _lower_all_neighbours(m):
    """Every neighbour of v in the prediction, not only the lower ones: the codes of vertices
    not yet decoded count as 0 (a decoder that zero-fills its code array)."""
    recon = m["recon"]

    def lower_neighbours(triangles, V):
        t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
        pairs = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [0, 2]]])
        pairs = np.concatenate([pairs, pairs[:, ::-1]])
        pairs = pairs[pairs[:, 0] != pairs[:, 1]]
        key = np.unique(pairs[:, 0] * np.int64(V) + pairs[:, 1])
        v, u = key // V, key % V
        start = np.zeros(V + 1, dtype=np.int64)
        np.cumsum(np.bincount(v, minlength=V), out=start[1:])
        return start, u

    def derived_codes(start, lower, d, bound=1 << 24):
        V = len(d)
        code = np.zeros((V, 3), dtype=np.int64)
        for v in range(V):
            nb = lower[start[v]:start[v + 1]]
            n = len(nb)
            for c in range(3):
                s = int(code[nb, c].sum())
                p = 0 if n == 0 else (2 * s + n) // (2 * n)
                code[v, c] = p + int(d[v, c])
                if abs(code[v, c]) > bound:
                    return None, (v, c, int(code[v, c]))
        return code, None

    recon.lower_neighbours = lower_neighbours
    recon.derived_codes = derived_codes


def _predict_previous(m):
    """Each code predicted from the previous vertex's (delta coding in vertex order) instead of
    the mean of the lower neighbours."""
    recon = m["recon"]

    def derived_codes(start, lower, d, bound=1 << 24):
        code = np.cumsum(np.asarray(d, dtype=np.int64), axis=0)
        bad = np.argwhere(np.abs(code) > bound)
        if len(bad):
            v, c = (int(x) for x in bad[0])
            return None, (v, c, int(code[v, c]))
        return code, None

    recon.derived_codes = derived_codes


def _kdrv_zstd_lenient(m):
    """The displacement's zstd frame decoded whatever it declares and whatever follows it, its
    first 6 V bytes used."""
    import zstandard
    chunks = m["chunks"]

    def lenient(data, size, where, kind=None):
        return zstandard.ZstdDecompressor().decompressobj().decompress(bytes(data))[:size]

    chunks._lenient = lenient



S = "recon"
MUTANTS = [
    # --- reconstruction.md preamble and 1.1 -----------------------------------------------------
    Mutant("dequant_f64", REC, "1.1", "every operation is an IEEE 754 binary32 (float32) "
           "operation", "c_j = float(k_j) * S - H evaluated in float64, rounded once",
           r"^(paper|interp_long)$",
           [(S, "c = [f32(kj.astype(np.float32)) * S - H for kj in k]",
             "c = [f32(kj.astype(np.float64) * np.float64(S) - np.float64(H)) for kj in k]")]),
    Mutant("dequant_sum_order", REC, "1.1", "s   = (c_0*c_0 + c_1*c_1) + c_2*c_2",
           "s summed as c_0*c_0 + (c_1*c_1 + c_2*c_2)", r"^(paper|interp_long)$",
           [(S, "s = (c[0] * c[0] + c[1] * c[1]) + c[2] * c[2]",
             "s = c[0] * c[0] + (c[1] * c[1] + c[2] * c[2])")]),
    Mutant("dequant_renormalise", REC, "1.1", "(The result is not renormalised.)",
           "the decoded quaternion normalised", r"^(paper|interp_long)$",
           [("decoder", "q = recon.dequantize(codes)",
             "q = recon.normalize(recon.dequantize(codes))")]),
    Mutant("dequant_kept_cyclic", REC, "1.1", "The kept components are the three indices other "
           "than `i`, in increasing order.", "kept components placed cyclically after i "
           "(i+1, i+2, i+3 mod 4)", r"^(paper|interp_long)$",
           [(S, "kept = [x for x in range(4) if x != drop]",
             "kept = [(drop + 1 + x) % 4 for x in range(3)]")]),
    Mutant("dequant_d_no_sqrt_guard", REC, "1.1",
           "d   = sqrt(1 - s) if (1 - s) > 0 else 0", "d = sqrt(|1 - s|)",
           r"^(paper|interp_long)$",
           [(S, "np.sqrt(np.maximum(one_minus, ZERO))", "np.sqrt(np.abs(one_minus))"),
            (S, "np.where(one_minus > ZERO, ", "np.where(True, ")]),
    # --- 1.2 slerp --------------------------------------------------------------------------------
    Mutant("slerp_sin_ratio_f64", REC, "1.2", "weight(s): ... sin(sθ)/sin θ with cos θ = d, as "
           "a series in m", "the weights computed as float64 sin ratios rounded to float32 "
           "(lerp when sin θ < 1e-6)", r"^(interp_long)$", replace=_slerp_sin_f64),
    Mutant("slerp_no_hemisphere", REC, "1.2", "if d < 0:  b = -b (all four components "
           "negated);  d = -d", "b not negated when d < 0 (the long way round)",
           r"^(interp_long)$", [(S, "    b[neg] = -b[neg]\n", "")]),
    Mutant("slerp_no_clamp", REC, "1.2", "if d > 1:  d = 1", "d not clamped to 1",
           r"^(interp_long)$", [(S, "    d = np.where(d > ONE, ONE, d).astype(np.float32)\n", "")]),
    Mutant("slerp_series_22", REC, "1.2", "for i = 1 .. 23:", "the series cut at 22 terms "
           "(an off-by-one of the range)", r"^(interp_long)$",
           [(S, "for i in range(1, 24):\n        fi = F32(i)\n        c.append",
             "for i in range(1, 23):\n        fi = F32(i)\n        c.append"),
            (S, "acc = c[23]\n    for i in range(22, -1, -1):",
             "acc = c[22]\n    for i in range(21, -1, -1):")]),
    Mutant("slerp_coef_reassoc", REC, "1.2", "c[i] = c[i-1] * ((s2 - fi*fi) / (fi * (2*fi + "
           "1)))", "c[i] = (c[i-1] * (s2 - fi*fi)) / (fi * (2*fi + 1))", r"^(interp_long)$",
           [(S, "c.append(c[i - 1] * ((s2 - fi * fi) / (fi * (TWO * fi + ONE))))",
             "c.append((c[i - 1] * (s2 - fi * fi)) / (fi * (TWO * fi + ONE)))")]),
    Mutant("slerp_power_sum", REC, "1.2", "acc = c[23]; for i = 22 down to 0:  acc = acc*m + "
           "c[i]", "the series summed with powers of m instead of Horner's scheme",
           r"^(interp_long)$", replace=_weight_power_sum),
    Mutant("slerp_no_normalise", REC, "1.2", "slerp(a, b, t) = normalize(r)",
           "r used without normalisation", r"^(interp_long|store_level1)$",
           [(S, "    return normalize(r)\n\n\ndef bone_matrices", "    return r\n\n\ndef "
             "bone_matrices")]),
    Mutant("slerp_weight_of_t_only", REC, "1.2", "wa = weight(1 - t);  wb = weight(t)",
           "wa = 1 - weight(t)", r"^(interp_long)$",
           [(S, "wa = _weight(ONE - t_arr, m)\n    wb = _weight(t_arr, m)",
             "wb = _weight(t_arr, m)\n    wa = ONE - wb")]),
    # --- 3 interpolated frames --------------------------------------------------------------------
    Mutant("interp_t_f64", REC, "3", "t   = float(i - a) / float(b - a)  ... s = 1 - t (float32)",
           "t and s = 1 - t computed in float64, each rounded to float32 once",
           r"^(interp_long)$",
           [(S, "t = F32(i - a) / F32(b - a)\n    s = ONE - t",
             "t = F32((i - a) / (b - a))\n    s = F32(1 - (i - a) / (b - a))")]),
    Mutant("interp_t_reciprocal", REC, "3", "t   = float(i - a) / float(b - a)",
           "t = float(i - a) * (1 / float(b - a))", r"^(interp_long)$",
           [(S, "t = F32(i - a) / F32(b - a)", "t = F32(i - a) * (ONE / F32(b - a))")]),
    Mutant("interp_lerp_form", REC, "3", "T_n = (s*t_a.x + t*t_b.x, ...)",
           "T_n = t_a + t*(t_b - t_a)", r"^(interp_long)$",
           [(S, "T = np.stack([s * ta[:, j] + t * tb[:, j] for j in range(3)]",
             "T = np.stack([ta[:, j] + t * (tb[:, j] - ta[:, j]) for j in range(3)]")]),
    Mutant("interp_slerp_of_s", REC, "3", "q_n = slerp(q_a, q_b, t)",
           "slerp from q_b to q_a by s (the anchors' roles exchanged)", r"^(interp_long)$",
           [(S, "q = slerp(qa, qb, t)", "q = slerp(qb, qa, s)")]),
    # --- 2 bone matrices and skinning -------------------------------------------------------------
    Mutant("matrix_translation_order", REC, "2",
           "T_r = (c_r + t_r) - ((R_r0*c_0 + R_r1*c_1) + R_r2*c_2)",
           "T_r = (c_r - R c) + t_r", r"^(paper|interp_long)$",
           [(S, "M[:, r, 3] = (c[:, r] + t[:, r]) - ((R[:, r, 0] * c[:, 0] + R[:, r, 1] * c[:, "
             "1])\n                                            + R[:, r, 2] * c[:, 2])",
             "M[:, r, 3] = (c[:, r] - ((R[:, r, 0] * c[:, 0] + R[:, r, 1] * c[:, 1])\n"
             "                                            + R[:, r, 2] * c[:, 2])) + t[:, r]")]),
    Mutant("matrix_rc_order", REC, "2", "((R_r0*c_0 + R_r1*c_1) + R_r2*c_2)",
           "R_r0*c_0 + (R_r1*c_1 + R_r2*c_2)", r"^(paper|interp_long)$",
           [(S, "((R[:, r, 0] * c[:, 0] + R[:, r, 1] * c[:, 1])\n"
             "                                            + R[:, r, 2] * c[:, 2])",
             "(R[:, r, 0] * c[:, 0] + (R[:, r, 1] * c[:, 1]\n"
             "                                            + R[:, r, 2] * c[:, 2]))")]),
    Mutant("matrix_diagonal_order", REC, "2", "1 - (yy + zz)", "(1 - yy) - zz",
           r"^(paper|interp_long)$",
           [(S, "R[:, 0, 0] = ONE - (yy + zz)", "R[:, 0, 0] = (ONE - yy) - zz"),
            (S, "R[:, 1, 1] = ONE - (xx + zz)", "R[:, 1, 1] = (ONE - xx) - zz"),
            (S, "R[:, 2, 2] = ONE - (xx + yy)", "R[:, 2, 2] = (ONE - xx) - yy")]),
    Mutant("matrix_transposed", REC, "2", "R = [ 1 - (yy + zz),   xy - wz, ... ]",
           "the transposed matrix (the inverse rotation)", r"^(paper)$",
           [(S, "R[:, 0, 1] = xy - wz", "R[:, 0, 1] = xy + wz"),
            (S, "R[:, 1, 0] = xy + wz", "R[:, 1, 0] = xy - wz")]),
    Mutant("skin_skip_zero_weights", REC, "2", "for k = 0..3 (all four, in order): ... Slots "
           "with weight 0 are evaluated too", "slots with weight 0 skipped", r"^(no_uvs)$",
           replace=_skin_skip_zero),
    Mutant("skin_reverse_slots", REC, "2", "for k = 0..3 (all four, in order)",
           "slots accumulated from 3 down to 0", r"^(paper|interp_long)$",
           [(S, "    for k in range(4):\n        wk = weights[:, k]",
             "    for k in (3, 2, 1, 0):\n        wk = weights[:, k]"),
            (S, "acc = term if k == 0 else acc + term", "acc = term if k == 3 else acc + term")]),
    Mutant("skin_row_order", REC, "2", "P_r = ((M_r0*x + M_r1*y) + M_r2*z) + M_r3",
           "P_r = M_r0*x + (M_r1*y + (M_r2*z + M_r3))", r"^(paper|interp_long)$",
           [(S, "P = np.stack([((Mb[:, r, 0] * x + Mb[:, r, 1] * y) + Mb[:, r, 2] * z) + "
             "Mb[:, r, 3]",
             "P = np.stack([Mb[:, r, 0] * x + (Mb[:, r, 1] * y + (Mb[:, r, 2] * z + "
             "Mb[:, r, 3]))")]),
    Mutant("skin_blend_matrices", REC, "2", "acc_r = acc_r + wk * P_r",
           "the weighted bone matrices blended first, then applied", r"^(paper|interp_long)$",
           replace=_skin_blend_matrices),
    Mutant("skin_float64", REC, "preamble", "every operation is an IEEE 754 binary32 (float32) "
           "operation", "skinning in float64, rounded at the end", r"^(paper|interp_long)$",
           replace=_skin_f64),
    Mutant("skin_direct_transform", REC, "2", "A decoder forms the 3×4 matrix M = [R | T]",
           "p' = R(p - c) + (c + t) evaluated per vertex", r"^(paper|interp_long)$",
           replace=_skin_direct),
    # --- 4 residual layer -------------------------------------------------------------------------
    Mutant("weld_largest_root", REC, "4", "`weld[v]` = the smallest vertex index u whose rest "
           "position has the same three float32 bit patterns", "the largest index as the root",
           r"^(seam_residual)$",
           [(S, "_, first, inverse = np.unique(bits, axis=0, return_index=True, "
             "return_inverse=True)\n    return first[inverse.reshape(-1)]",
             "_, first, inverse = np.unique(bits[::-1], axis=0, return_index=True, "
             "return_inverse=True)\n    return (len(bits) - 1 - first[inverse.reshape(-1)])"
             "[::-1]")]),
    Mutant("weld_none", REC, "4", "N[weld[a]] += n;  N[weld[b]] += n;  N[weld[c]] += n",
           "no welding: each vertex accumulates its own triangles", r"^(residual_q5)$",
           [("decoder", "weld = recon.weld_classes(kf.positions)",
             "weld = np.arange(len(kf.positions))")]),
    Mutant("normals_float64_sums", REC, "4", "N[weld[a]] += n ... (per component, in this "
           "order)", "normals accumulated in float64 (np.bincount)", r"^(residual_q5)$",
           replace=_normals_f64),
    Mutant("normals_reciprocal", REC, "4", "(`sqrt(l)` is computed once and each component "
           "divided by it.)", "components multiplied by 1/sqrt(l)", r"^(residual_q5)$",
           [(S, "nu = np.stack([N[:, j] / sq for j in range(3)], axis=1)",
             "nu = np.stack([N[:, j] * (ONE / sq) for j in range(3)], axis=1)")]),
    Mutant("normals_unit_faces", REC, "4", "n  = (e1.y*e2.z - e1.z*e2.y, ...)  N[weld[a]] += n",
           "face normals normalised before they are summed", r"^(residual_q5)$",
           [(S, "    N = np.zeros_like(P, dtype=np.float32)\n",
             "    n = (n / np.sqrt((n[:, 0:1] * n[:, 0:1] + n[:, 1:2] * n[:, 1:2]) + n[:, 2:3] "
             "* n[:, 2:3])).astype(np.float32)\n    N = np.zeros_like(P, dtype=np.float32)\n")]),
    Mutant("normals_edges_from_b", REC, "4", "e1 = P[b] - P[a];  e2 = P[c] - P[a]",
           "the second edge taken from b: e2 = P[c] - P[b] (the same cross product in exact "
           "arithmetic)", r"^(residual_q5)$",
           [(S, "    e2 = P[c] - P[a]\n    n = np.stack",
             "    e2 = P[c] - P[b]\n    n = np.stack")]),
    Mutant("normals_of_rest", REC, "4", "n = normal[v] computed from the skinned positions "
           "before any displacement", "the keyframe's rest normals", r"^(residual_q5)$",
           replace=_normals_rest),
    Mutant("displace_reassoc", REC, "4", "`d = float(r[v]) * h`, then `P[v] = (P.x + d*n.x, "
           "...)`", "P + r*(h*n)", r"^(residual_q5)$",
           [(S, "d = r.astype(np.float32) * h\n    return np.stack([P[:, j] + d * normal[:, j]",
             "d = r.astype(np.float32)\n    return np.stack([P[:, j] + d * (h * normal[:, j])")]),
    Mutant("residual_float_chain", FMT, "7.4", "For a predicted record, `r_i[v] = r_base[v] + "
           "value[v]` (integers)", "each record's values scaled by the step and the "
           "displacements summed in float32", r"^(residual_q5|seam_residual)$",
           replace=_residual_float_chain),
    Mutant("residual_own_values_only", FMT, "7.4", "For a predicted record, `r_i[v] = "
           "r_base[v] + value[v]`", "a predicted record's own values without its base",
           r"^(residual_q5)$",
           [("decoder", "r = values if r is None else r + values",
             "r = values")]),
    # --- 4.1 subdivision --------------------------------------------------------------------------
    Mutant("subdiv_mid_from_edge", REC, "4.1", "For midpoint e with weld edge {u, w} ... m = "
           "((P[u].x + P[w].x) * 0.5, ...)", "midpoints from an edge's own endpoints instead "
           "of the weld roots", r"^(seam_residual)$", replace=_subdiv_mid_from_edge),
    Mutant("subdiv_sorted_edges", REC, "4.1", "The first time an edge is visited it gets the "
           "next *new vertex*", "new vertices in sorted edge order", r"^(subdivision)$",
           replace=_subdiv_sorted_edges),
    Mutant("subdiv_sorted_midpoints", REC, "4.1", "The first time a weld edge is visited it "
           "gets the next *midpoint* index", "midpoint values in sorted weld-edge order",
           r"^(subdivision)$", replace=_subdiv_sorted_midpoints),
    Mutant("subdiv_edge_visit_order", REC, "4.1", "visit its edges (a, b), (b, c), (c, a) in "
           "this order", "edges visited (a, b), (c, a), (b, c)", r"^(subdivision)$",
           [("subdivision", "ab, bc, ca = new_vertex(a, b), new_vertex(b, c), new_vertex(c, a)",
             "ab, ca, bc = new_vertex(a, b), new_vertex(c, a), new_vertex(b, c)")]),
    Mutant("subdiv_child_order", REC, "4.1", "`(a, ab, ca)`, `(ab, b, bc)`, `(ca, bc, c)`, "
           "`(ab, bc, ca)`", "the centre triangle first", r"^(subdivision)$",
           [("subdivision", "[(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]",
             "[(ab, bc, ca), (a, ab, ca), (ab, b, bc), (ca, bc, c)]")]),
    Mutant("subdiv_dir_displaced", REC, "4.1", "n the §4 normals (of the skinned positions, "
           "before displacement)", "the direction from the displaced positions' normals",
           r"^(subdivision)$", replace=_subdiv_dir_displaced),
    Mutant("subdiv_dir_unnormalised", REC, "4.1", "dir = (s.x/sqrt(l), ...)",
           "dir = s * 0.5 (the mean of two unit normals, not renormalised)", r"^(subdivision)$",
           [("subdivision", "d = [np.where(ok, s[j] / sq, ZERO)",
             "d = [np.where(ok, s[j] * HALF, ZERO)")]),
    Mutant("subdiv_uv_from_roots", REC, "4.1", "new vertex V + j of edge (a, b) takes ((u_a + "
           "u_b) * 0.5, ...) (float32; each copy at a seam its own)", "UVs from the weld roots",
           r"^(subdivision|seam_residual)$", replace=_subdiv_uv_roots),
    Mutant("subdiv_midpoint_step", FMT, "7.4", "d   = float(r_e) * h_m", "the vertex step h "
           "used for the midpoints", r"^(subdivision)$",
           [("decoder", "P = subdivision.positions(st, P, n, sub[1], sub[0])",
             "P = subdivision.positions(st, P, n, sub[1], res[1])")]),
    # --- output normals (reconstruction.md 5 item 5; spec/conformance.md 2.1 normals digest) ----
    Mutant("output_normals_before_displacement", REC, "5", "normals, when output, are the §4 "
           "normals of the final P", "a residual frame's output normals from the skinned "
           "positions (before the displacement)", r"^(residual_q5)$",
           [("t3dv_decode", "recon.normals(P, tris, weld)",
             "recon.normals(recon.SKINNED[\"P\"] if len(recon.SKINNED.get(\"P\", ())) == "
             "len(P) else P, tris, weld)")], replace=_normals_before_displacement),
    Mutant("output_normals_unwelded", REC, "4", "normal[v] = n_{weld[v]}", "output normals "
           "per vertex, without weld classes", r"^(paper)$",
           [("t3dv_decode", "recon.normals(P, tris, weld)",
             "recon.normals(P, tris, np.arange(len(P)))")]),
    Mutant("output_weld_new_vertices", REC, "4.1", "for a new vertex, the smallest new vertex "
           "index with the same weld edge", "each new vertex its own weld class",
           r"^(subdivision)$",
           [("subdivision", "st.V + first[st.midpoint_of]])",
             "st.V + np.arange(len(st.midpoint_of))])")]),
    # --- t3dv-format.md 7.1: canonical layout, UVs ----------------------------------------------
    Mutant("no_uvs_as_zero", FMT, "7.1", "at most one `TEX_COORD` (2 × float32) — present in "
           "every submesh or in none", "a keyframe without UVs output with UVs (0, 0)",
           r"^(no_uvs)$", replace=_no_uvs_zero),
    # --- 3.3 and 6: streams split over chunks, index rules -------------------------------------
    Mutant("stream_first_chunk_only", FMT, "3.3", "A stream MAY be split over several chunks of "
           "the same type", "records read from the first chunk of the stream's type",
           r"^(interp_long|seam_residual)$", replace=_split_first_chunk),
    Mutant("interp_anchor_recursive", FMT, "7.3", "A reader MUST check ... that their records "
           "are stored (kind 0)", "an interpolated anchor resolved recursively",
           r"^r27_", replace=_interp_recursive),
    Mutant("interp_anchor_keyframe", FMT, "7.3", "A reader MUST check ... that both frames use "
           "the same keyframe as *i*", "the anchors' keyframes not checked",
           r"^r26_",
           [("decoder", "if self._entry_keyframe(a) != k or self._entry_keyframe(b) != k:",
             "if False:")]),
    Mutant("interp_anchor_order", FMT, "7.3", "A reader MUST check that `from < i < to < "
           "frame_count`", "only from < to < frame_count checked (anchors on one side of i "
           "extrapolate)", r"^(r12|r28)_",
           [("decoder", "if not (a < i < b < f.frame_count):",
             "if not (a < b < f.frame_count):")]),
    Mutant("resd_chain_range", FMT, "7.4", "Every `r_i[v]` MUST lie in [−32767, 32767].",
           "the decoded chain's sums not range-checked", r"^r22_",
           [("decoder", "            if (np.abs(r) > 32767).any():\n",
             "            if False:\n")]),
    Mutant("resd_step_identical", FMT, "7.4", "`base_frame` MUST ... have a residual record "
           "with bit-identical `step`", "the steps of a chain not compared",
           r"^r23_",
           [("decoder", "elif np.float32(h).view(np.uint32) != np.float32(step).view("
             "np.uint32):", "elif False:")]),
    Mutant("resd_base_keyframe", FMT, "7.4", "`base_frame` MUST be < *i*, use the same "
           "keyframe", "the base's keyframe not checked", r"^r24_",
           [("decoder", "if self._entry_keyframe(base) != k:", "if False:")]),
    Mutant("resd_chain_intra", FMT, "7.4", "the chain ends at an intra record, which MUST be the "
           "frame's `residual_intra` in the index", "the chain's intra frame not compared with "
           "the index", r"^r25_",
           [("decoder", "if j != intra:", "if False:")]),
    Mutant("resd_base_precedes", FMT, "7.4", "`base_frame` MUST be < *i*",
           "base_frame == i accepted (<= instead of <)", r"^r15_",
           [("decoder", "if base == NONE or base >= j:", "if base == NONE or base > j:")]),
    Mutant("resd_value_range", FMT, "7.4", "the value is `(z >> 1) XOR −(z AND 1)`, and MUST lie "
           "in [−32767, 32767]", "the int16 range [-32768, 32767] accepted", r"^r14_",
           [("chunks", "if (np.abs(values) > 32767).any():",
             "if ((values > 32767) | (values < -32768)).any():"),
            ("decoder", "if (np.abs(r) > 32767).any():",
             "if ((r > 32767) | (r < -32768)).any():")]),
    Mutant("resd_midpoint_count", FMT, "7.4", "M; MUST equal the keyframe's number of weld "
           "edges", "fewer midpoints accepted (missing ones taken as 0)",
           r"^r29_",
           [("decoder", "if len(sub[1]) != len(st.weld_edges):",
             "if len(sub[1]) > len(st.weld_edges):"),
            ("subdivision", "dist = r.astype(np.float32) * h",
             "dist = np.concatenate([r, np.zeros(len(u) - len(r), r.dtype)]).astype("
             "np.float32) * h")]),
    # --- checks that must reject (the existing must-reject vectors) -----------------------------
    Mutant("no_payload_checksum", FMT, "3.1", "A reader MUST reject ... (when it reads the "
           "payload) a mismatching `payload_xxh3`", "payload checksums not checked", r"^(r02|r30)_",
           [("container", "        if xxh3(p) != payload_x:\n            raise corrupt(self.where("
             "offset, ctype), \"payload checksum mismatch\")",
             "        if False:\n            raise corrupt(self.where("
             "offset, ctype), \"payload checksum mismatch\")")]),
    Mutant("unknown_critical_skipped", FMT, "3.2", "A reader that does not know the type MUST "
           "reject the file", "unknown critical chunks skipped like ancillary ones", r"^r03_",
           [("container", "if not c.known and 65 <= ctype[0] <= 90:", "if False:")]),
    Mutant("skin_unused_slot_ids", FMT, "7.2", "Unused slots have weight 0 and still a valid "
           "bone id.", "bone ids checked only where the weight is non-zero", r"^r07_",
           [("chunks", "    if (ids >= bones).any():\n        vtx",
             "    if False:\n        vtx"),
            ("chunks", "    return pivots.astype(np.float32), ids, weights",
             "    if ((ids >= bones) & (weights > 0)).any():\n        raise corrupt(w, 'bone')\n"
             "    ids = np.minimum(ids, bones - 1)\n"
             "    return pivots.astype(np.float32), ids, weights")]),
    Mutant("skin_weight_sum_unchecked", FMT, "7.2", "The three stored weights of a vertex MUST "
           "sum to at most 2^15", "slot 0's weight clamped at 0 instead", r"^r08_",
           [("chunks", "    if (sums > 1 << 15).any():\n        vtx",
             "    if False:\n        vtx"),
            ("chunks", "((1 << 15) - sums)[:, None]",
             "np.maximum((1 << 15) - sums.astype(np.int64), 0)[:, None]")]),
    Mutant("zstd_declared_size", FMT, "7.2", "The zstd frame MUST declare its content size, "
           "which MUST be exactly `10·V`", "the first 10 V decoded bytes used", r"^r09_",
           [("chunks", "    if params.content_size != size or (size == 0 and "
             "params.content_size != 0):\n        raise",
             "    if False:\n        raise"),
            ("chunks", "    if len(out) != size:\n        raise",
             "    out = out[:size]\n    if len(out) != size:\n        raise"),
            ("chunks", "if not dobj.eof or dobj.unused_data:", "if not dobj.eof:")]),
    Mutant("xfrm_step_nan", FMT, "7.3", "`translation_step` f32, > 0 and finite",
           "only step <= 0 rejected (NaN passes)", r"^r10_",
           [("chunks", "if not (np.isfinite(step) and step > 0):\n        raise corrupt(w, f\""
             "translation_step", "if step <= 0:\n        raise corrupt(w, f\"translation_step")]),
    Mutant("xfrm_rotation_bits", REC, "1.1", "only the low 47 bits may be set (a decoder MUST "
           "reject any other value as corrupt)", "the code masked to 47 bits", r"^r11_",
           [("chunks", "    if (codes >> np.uint64(47)).any():\n        bone",
             "    codes &= np.uint64((1 << 47) - 1)\n    if (codes >> np.uint64(47)).any():\n"
             "        bone")]),
    Mutant("xfrm_bone_count", FMT, "7.3", "`bone_count` MUST equal the keyframe's B",
           "bone_count not compared (the keyframe's B bones read)", r"^r13_",
           [("chunks", "    if n != bones:\n        raise corrupt(w, f\"{n} bones, the",
             "    if False:\n        raise corrupt(w, f\"{n} bones, the")]),
    Mutant("residual_intra_unchecked", FMT, "6.2", "`residual_intra` ... names an *intra "
           "frame* (a frame whose `residual_intra` is itself)", "not checked at open (the "
           "chain's own check then compares with it)", r"^r16_",
           [("container", "bad(has_intra & (intra[safe] != safe),", "bad(has_intra & False,"),
            ("decoder", "if j != intra:", "if False:")]),
    Mutant("texture_ref_off_by_one", FMT, "7.1", "texture references < number of TEXR chunks",
           "a reference equal to the count accepted (as none)", r"^r18_",
           [("chunks", "if tex != NONE and tex >= len(f.texr):",
             "if tex != NONE and tex > len(f.texr):"),
            ("chunks", "        if tex != NONE:\n            t = f.texr[tex]",
             "        if tex != NONE and tex < len(f.texr):\n            t = f.texr[tex]")]),
    Mutant("padding_unchecked", FMT, "3.1", "A reader MUST reject a non-zero padding byte",
           "padding not read", r"^r20_",
           [("container", "            if any(d[p0:p0 + pad(cbytes)]):", "            if False:")]),
    Mutant("major_unchecked", FMT, "2.1", "MUST reject a `version_major` other than 1",
           "any major >= 1 accepted", r"^r21_",
           [("container", "if major != MAJOR:", "if major < MAJOR:")]),
    Mutant("max_frames_exclusive", FMT, "9", "max_frames | 1 048 576 (2^20 ...)",
           "frame_count = max_frames rejected (>= instead of >)", r"^profile_limits$",
           [("container", "if self.frame_count > MAX_FRAMES:", "if self.frame_count >= "
             "MAX_FRAMES:")]),
    Mutant("max_record_slots_exclusive", FMT, "9", "max_record_slots | 8",
           "8 record slots rejected", r"^ancillary$",
           [("container", "if not 2 <= slots <= MAX_RECORD_SLOTS:", "if not 2 <= slots < "
             "MAX_RECORD_SLOTS:")]),
    Mutant("index_position_strict", FMT, "2.2", "a reader MUST NOT reject a file for an INDX "
           "elsewhere between HEAD and TRLR", "a standard-layout INDX required just before TRLR",
           r"^index_inside$",
           [("container", "if self.faststart and self.index_chunk != 1:",
             "if (self.faststart and self.index_chunk != 1) or (not self.faststart and "
             "self.index_chunk != len(ch) - 2):")]),
    Mutant("newer_minor_reserved_strict", FMT, "1", "In a file with a newer minor version a "
           "reader MUST ignore them", "reserved XFRM bytes rejected in every minor",
           r"^newer_minor$",
           [("chunks", "if any(b[1:4]) and not f.newer:", "if any(b[1:4]):")]),
    Mutant("unknown_ancillary_flags", FMT, "3.2", "A chunk whose `flags` contain a bit the "
           "reader does not know is treated as a chunk of unknown type", "a chunk with unknown "
           "flags rejected whatever its case", r"^ancillary$",
           [("container", "if not c.known and 65 <= ctype[0] <= 90:",
             "if not c.known and (65 <= ctype[0] <= 90 or cflags):")]),
    # --- dictionary.md 13.2 skim timelines ---------------------------------------------------
    Mutant("skim_stored_as_timeline", DIC, "13.2", "Per skim level its stored frames and output "
           "timeline", "the level's stored frames taken as its timeline",
           r"^store_level1_skim",
           [("chunks", "        runs()  # stored frames: decoding uses the index's records\n"
             "        tl = runs()", "        tl = runs()\n        runs()")]),
    Mutant("skim_run_gap", DIC, "13.2", "run i starts at `g` for i = 0 and at `end(i−1) + 1 + "
           "g` after",
           "a run's gap counted from the previous run's end without the 1",
           r"^(cycles_skim|revisit_skim)",
           [("chunks", "start = g if i == 0 else end + 1 + g", "start = g if i == 0 else end + "
             "g")]),

    # --- format 2.0 (t3dv-format-2.md, derived keyframes) -------------------------------------
    Mutant("kdrv_predict_half_even", FMT2, "4", "p = 0 if n == 0, else floor((2*sum + n) / "
           "(2*n)) -- floor toward -inf", "the mean of the lower neighbours rounded half to "
           "even", r"^kdrv_codes$",
           [(S, "cv.append((2 * s + n) // (2 * n) + dv[c])",
             "cv.append(round(__import__('fractions').Fraction(s, n)) + dv[c])")]),
    Mutant("kdrv_predict_truncate", FMT2, "4", "floor((2*sum + n) / (2*n)) -- floor toward "
           "-inf", "the division truncated toward zero (C's integer division)",
           r"^kdrv_codes$",
           [(S, "cv.append((2 * s + n) // (2 * n) + dv[c])",
             "cv.append((abs(2 * s + n) // (2 * n)) * (1 if 2 * s + n >= 0 else -1) + dv[c])")]),
    Mutant("kdrv_predict_half_away", FMT2, "4", "p is the mean of the neighbours' codes rounded "
           "half up", "the mean rounded half away from zero (lround)", r"^kdrv_codes$",
           [(S, "cv.append((2 * s + n) // (2 * n) + dv[c])",
             "cv.append((1 if s >= 0 else -1) * ((2 * abs(s) + n) // (2 * n)) + dv[c])")]),
    Mutant("kdrv_predict_float32", FMT2, "4", "n = |L(v)|;   sum = ... -- exact integers",
           "the mean as floor(float32(sum) / float32(n) + 0.5)", r"^kdrv_codes$",
           [(S, "cv.append((2 * s + n) // (2 * n) + dv[c])",
             "cv.append(int(np.floor(np.float32(s) / np.float32(n) + np.float32(0.5))) + "
             "dv[c])")]),
    Mutant("kdrv_lower_all_neighbours", FMT2, "4", "L(v) is the set of vertices u < v that are "
           "corners of a triangle of b that also has v as a corner", "every neighbour counted, "
           "the codes not yet decoded as 0", r"^kdrv_chain$", replace=_lower_all_neighbours),
    Mutant("kdrv_lower_multiplicity", FMT2, "4", "Each such u counts once, however many "
           "triangles it shares with v", "u counted once per triangle shared with v",
           r"^kdrv_chain$",
           [(S, "key = np.unique(hi[keep] * np.int64(V) + lo[keep])",
             "key = np.sort(hi[keep] * np.int64(V) + lo[keep])")]),
    Mutant("kdrv_predict_previous", FMT2, "4", "p ... the mean of the neighbours' codes",
           "codes predicted from the previous vertex (delta coding)", r"^kdrv_chain$",
           replace=_predict_previous),
    Mutant("kdrv_pivots_own_for_derivation", FMT2, "4", "Form the matrix M_n ... about the "
           "**base's** pivot c = P_b[n], not the KDRV's pivots", "the derivation skinned about "
           "the KDRV's pivots", r"^kdrv_chain$",
           [("decoder", "M = recon.bone_matrices(q, t, base.pivots)",
             "M = recon.bone_matrices(q, t, d.pivots)")]),
    Mutant("kdrv_pivots_base_for_frames", FMT2, "5", "step 3 uses its pivots, the KDRV's",
           "the frames of a derived keyframe skinned about its base's pivots", r"^kdrv_chain$",
           [("decoder", "kf.pivots, kf.ids, kf.weights = d.pivots, base.ids, base.weights",
             "kf.pivots, kf.ids, kf.weights = base.pivots, base.ids, base.weights")]),
    Mutant("kdrv_pivots_root_for_derivation", FMT2, "2", "A derived keyframe's B, bone ids and "
           "weights are its base's. Its pivots are its KDRV's own.", "a derived base's pivots "
           "taken as its root's SKIN pivots (in the next link's derivation)", r"^kdrv_chain$",
           [("decoder", "M = recon.bone_matrices(q, t, base.pivots)",
             "M = recon.bone_matrices(q, t, getattr(base, 'root_pivots', base.pivots))"),
            ("decoder", "kf.depth = base.depth + 1",
             "kf.depth = base.depth + 1\n        kf.root_pivots = getattr(base, 'root_pivots', "
             "base.pivots)")]),
    Mutant("kdrv_rest_of_root", FMT2, "4", "S = R_b skinned by the matrices M", "a derived "
           "keyframe's rest built from its root's rest (every link derived from the coded "
           "keyframe)", r"^kdrv_chain$",
           [("decoder", "S = recon.skin(M, base.positions, base.ids, base.weights)",
             "S = recon.skin(M, getattr(base, 'root_rest', base.positions), base.ids, "
             "base.weights)"),
            ("decoder", "kf.depth = base.depth + 1",
             "kf.depth = base.depth + 1\n        kf.root_rest = getattr(base, 'root_rest', "
             "base.positions)")]),
    Mutant("kdrv_planes_lows_first", FMT2, "3.2", "six planes of V bytes, in this order: x low "
           "bytes, x high bytes, y low, y high, z low, z high", "the planes read as x, y, z low "
           "bytes, then x, y, z high bytes (SKIN's grouping)", r"^kdrv_chain$",
           [("chunks", "z = a[0::2] | (a[1::2] << 8)", "z = a[0:3] | (a[3:6] << 8)")]),
    Mutant("kdrv_planes_high_first", FMT2, "3.2", "`low` is byte v of plane 2c and `high` is "
           "byte v of plane 2c + 1", "the high byte's plane first", r"^kdrv_chain$",
           [("chunks", "z = a[0::2] | (a[1::2] << 8)", "z = (a[0::2] << 8) | a[1::2]")]),
    Mutant("kdrv_zigzag_off_by_one", FMT2, "3.2", "d[v][c] = (z >> 1) XOR -(z AND 1)",
           "an odd z decoded as -(z >> 1)", r"^kdrv_chain$",
           [("chunks", "d.differences = np.ascontiguousarray(((z >> 1) ^ -(z & 1)).T)",
             "d.differences = np.ascontiguousarray(np.where(z & 1, -(z >> 1), z >> 1).T)")]),
    Mutant("kdrv_step_float64", FMT2, "4", "R_k[v][c] = S[v][c] + float(code[v][c]) * step -- "
           "float32 multiply, then add", "product and sum in float64, rounded once (as a fused "
           "multiply-add would)", r"^kdrv_codes$",
           [(S, "return (S.astype(np.float32) + codes.astype(np.float32) * F32(step)).astype("
             "np.float32)", "return (S.astype(np.float64) + codes.astype(np.float64) * "
             "np.float64(F32(step))).astype(np.float32)")]),
    Mutant("kdrv_weld_from_base", FMT2, "4", "Its **weld classes** are those of "
           "`reconstruction.md` §4 computed from R_k as the rest positions, not *b*'s",
           "a derived keyframe's weld classes copied from its base", r"^(kdrv_chain|r116_.*)$",
           [("decoder", "kf.lower = base.lower",
             "kf.lower = base.lower\n        kf.weld = getattr(base, 'weld', None)\n"
             "        kf.weld = recon.weld_classes(base.positions) if kf.weld is None else "
             "kf.weld")]),
    Mutant("kdrv_numbering_kfrm_first", FMT2, "2", "*keyframe k* is the *k*-th chunk of type "
           "KFRM or KDRV in file order", "keyframes numbered over the KFRM chunks, the KDRV "
           "chunks after them", r"^kdrv_interleaved$",
           [("container", "self.keyframes = [c for c in known if c.type in (b\"KFRM\", "
             "b\"KDRV\")]", "self.keyframes = [c for c in known if c.type == b\"KFRM\"] + "
             "[c for c in known if c.type == b\"KDRV\"]")]),
    Mutant("kdrv_skin_by_keyframe", FMT2, "2", "The *j*-th SKIN chunk belongs to the *j*-th "
           "KFRM chunk, whose keyframe number may be larger than *j*", "SKIN k taken for "
           "keyframe k", r"^kdrv_interleaved$",
           [("chunks", "c = f.skin[f.coded[k]]", "c = f.skin[min(k, len(f.skin) - 1)]")]),
    Mutant("kdrv_skin_per_keyframe", FMT2, "2", "1.0 §7.2's \"one per keyframe\" becomes "
           "\"one per KFRM\"", "one SKIN per keyframe required (1.0's rule kept)",
           r"^kdrv_small$",
           [("container", "if len(self.skin) != len(self.kfrm):",
             "if len(self.skin) != len(self.keyframes):")]),
    Mutant("kdrv_code_bound_exclusive", FMT2, "4", "MUST satisfy |code| <= 2^24", "a code of "
           "exactly +-2^24 rejected", r"^kdrv_codes$",
           [(S, "if abs(cv[c]) > bound:", "if abs(cv[c]) >= bound:")]),
    Mutant("kdrv_code_bound_unchecked", FMT2, "4", "A reader MUST reject a code with |code| > "
           "2^24 as corrupt", "codes not bounded", r"^r107_",
           [(S, "if abs(cv[c]) > bound:", "if False:")]),
    Mutant("kdrv_step_upper_unchecked", FMT2, "3.1", "step: MUST be finite, > 0 and <= 1.0",
           "a step above 1 accepted", r"^r89_",
           [("chunks", "if not (np.isfinite(step) and step > 0 and step <= 1):",
             "if not (np.isfinite(step) and step > 0):")]),
    Mutant("kdrv_step_nan", FMT2, "3.1", "step: MUST be finite", "only step <= 0 and > 1 "
           "rejected (NaN passes)", r"^r90_",
           [("chunks", "if not (np.isfinite(step) and step > 0 and step <= 1):",
             "if step <= 0 or step > 1:")]),
    Mutant("kdrv_pivot_unchecked", FMT2, "3.1", "pivots: Each MUST be finite", "the KDRV's "
           "pivots not checked", r"^r10[23]_",
           [("chunks", "    if not np.isfinite(pivots).all():\n        bone = int(",
             "    if False:\n        bone = int(")]),
    Mutant("kdrv_zstd_lenient", FMT2, "3.2", "it MUST declare its content size, and that size "
           "MUST be exactly 6·V ...; it MUST fill the rest of the payload exactly", "the "
           "displacement decoded whatever its frame declares or what follows it",
           r"^r10[456]_",
           [("chunks", "planes = zstd_exact(p[end:], 6 * vertex_count,",
             "planes = _lenient(p[end:], 6 * vertex_count,")], replace=_kdrv_zstd_lenient),
    Mutant("kdrv_in_major1", FMT2, "1", "A reader MUST reject a KDRV chunk in a major-1 file as "
           "an unknown critical chunk", "KDRV known in every major", r"^r109_",
           [("container", "known_types = KNOWN_2 if self.major == MAJOR_2 else KNOWN",
             "known_types = KNOWN_2")]),
    Mutant("kdrv_major2_without_kdrv", FMT2, "1", "A reader MUST reject a major-2 file that "
           "holds no KDRV chunk as *unsupported*", "a major-2 file without KDRV read as 1.0",
           r"^r110_", [("container", "if self.major == MAJOR_2 and not self.kdrv:",
                        "if False:")]),
    Mutant("kdrv_depth_unlimited", FMT2, "7", "max_derivation_depth | 64", "chains of any "
           "depth decoded", r"^r108_",
           [("decoder", "if len(chain) >= MAX_DERIVATION_DEPTH:", "if False:"),
            ("decoder", "if base.depth + len(chain) > MAX_DERIVATION_DEPTH:", "if False:")]),
    Mutant("kdrv_depth_exclusive", FMT2, "7", "max_derivation_depth | 64 (KDRV links from a "
           "keyframe back to its coded root)", "a chain of exactly 64 links rejected",
           r"^kdrv_depth64$",
           [("decoder", "if base.depth + len(chain) > MAX_DERIVATION_DEPTH:",
             "if base.depth + len(chain) >= MAX_DERIVATION_DEPTH:")]),
]
