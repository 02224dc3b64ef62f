"""Hand-built valid vectors of format 2.0 (spec/t3dv-format-2.md; suite 4, conformance/extend2):
coded keyframes of committed 1.0 vectors with KDRV chunks (derived keyframes) whose transforms,
pivots, steps and displacement codes are chosen so that each rule of 2.0 is exercised and
each misreading listed in mutants/mutants.py changes a digest of the check frames. Each builder
is deterministic (seeded) and returns (bytes, check frames). Frame records follow
spec/t3dv-format.md 7.3-7.4 (lib/crafted.py)."""


import numpy as np

import crafted
import derived
from derived import CODE_BOUND, Coded, assemble, decoded_keyframes, encode_codes, kdrv
from t3dvfile import NONE, Model

RESIDUAL_STEP = 3.0e-5
MIDPOINT_STEP = 4.0e-5


def _pivots(rng, pivots, spread):
    """A derived keyframe's own pivots: its base's moved by up to `spread` metres."""
    return (np.asarray(pivots, np.float32)
            + rng.uniform(-spread, spread, size=np.shape(pivots))).astype(np.float32)


def _seam_choose(rng, coded, spread, closed_share=0.5):
    """Codes of a random walk (prediction + a uniform difference in +-spread), except that the
    copies of a UV seam in one of every two groups take their first copy's code (the seam stays
    closed: bit-identical R_k), the others their own (the seam opens: weld classes of the
    derived keyframe differ from its base's)."""
    follow = {}
    for i, g in enumerate(coded.copies()):
        if i % round(1 / closed_share) == 0:
            for v in g[1:]:
                follow[v] = g[0]

    def choose(v, c, p, codes):
        if v in follow:
            return codes[follow[v]][c]
        return p + int(rng.integers(-spread, spread + 1))
    return choose


class Chain:
    """Derived keyframes over one root: per keyframe its pivots (what the next link's
    transforms turn about) and the KDRV payloads."""

    def __init__(self, root):
        self.root = root
        self.pivots = {}

    def coded(self, k):
        self.pivots[k] = np.asarray(self.root.pivots, np.float32)

    def derive(self, rng, k, base, step, choose, angle=0.2, pivot_spread=0.05):
        """KDRV payload of keyframe k derived from `base` (whose pivots are known here)."""
        r = self.root
        transforms = derived.moderate_record(rng, r.B, angle=angle, spread=400)
        self.pivots[k] = _pivots(rng, self.pivots[base], pivot_spread)
        self.codes, diff = encode_codes(r.lower, choose)
        return kdrv(base, r.V, step, transforms, self.pivots[k], diff)


def _frames(rng, plan, keys, tmp, data_of):
    """Frame tuples of `plan`: per frame (keyframe, transform, residual) with transform 'S'
    (stored) or (a, b) (interpolated from a to b) and residual None, ('intra', sub) or
    ('pred', base, sub); keys[k] = (B, V). A subdivided record's midpoint count is keyframe k's
    number of weld edges, from data_of(plain frames) decoded by the Python decoder."""
    still = np.random.default_rng(0)
    plain = [(k, derived.moderate_record(still, keys[k][0]), None, NONE) for k, _, _ in plan]
    need = sorted({k for k, _, r in plan if r is not None and r[-1]})
    edges = {k: v[1] for k, v in decoded_keyframes(data_of(plain), need, tmp).items()}
    frames, intra = [], []
    for i, (k, t, r) in enumerate(plan):
        B, V = keys[k]
        x = derived.moderate_record(rng, B) if t == "S" else crafted.interpolated(*t)
        if r is None:
            frames.append((k, x, None, NONE))
            intra.append(NONE)
            continue
        kind = 0 if r[0] == "intra" else 1
        vals = rng.integers(-1500 if kind == 0 else -300, 1501 if kind == 0 else 301, size=V)
        mid = (MIDPOINT_STEP, rng.integers(-900, 901, size=edges[k])) if r[-1] else None
        base = NONE if kind == 0 else r[1]
        rec = crafted.residual(kind, vals, RESIDUAL_STEP, base, mid)
        intra.append(i if kind == 0 else intra[base])
        frames.append((k, x, rec, intra[i]))
    return frames


def chain(single, tmp):
    """A chain of derived keyframes of depth 3 and a branch over single_mesh's keyframe (two
    submeshes, UV seams, 128 bones): keyframe 0 coded, 1 derived from 0, 2 from 1, 3 from 2
    (depth 3), 4 from 1 (depth 2). Steps 3.1e-4, 7.7e-4, 1.3e-4 and 2e-3 m; every link has its
    own pivots (its base's moved by up to 5 cm) and moderate rotations, so the base's pivots
    turn the derivation and the KDRV's the frames. Codes are random walks around the
    prediction; the copies of half the UV seams share their first copy's code (closed seams),
    the others do not, so the derived keyframes' weld classes (recomputed from R_k) differ from
    the base's: normals and the midpoint counts of subdivided frames depend on it. Frames run
    out of chain order (keyframe 3's first, then 1's, then the root's, then 2's and 4's) with
    stored and interpolated transforms and intra, predicted and subdivided residuals on derived
    keyframes; a skim chunk with levels 0-3 (entries kdrv_chain_skim2 and _skim3)."""
    rng = np.random.default_rng(2001)
    root = Coded(single, tmp)
    ch = Chain(root)
    ch.coded(0)
    k1 = ch.derive(rng, 1, 0, 3.1e-4, _seam_choose(rng, root, 40))
    k2 = ch.derive(rng, 2, 1, 7.7e-4, _seam_choose(rng, root, 25))
    k3 = ch.derive(rng, 3, 2, 1.3e-4, _seam_choose(rng, root, 60))
    k4 = ch.derive(rng, 4, 1, 2.0e-3, _seam_choose(rng, root, 8))
    order = [("TEXR", root.texr[0]), ("TEXR", root.texr[1]), ("KFRM", root.kfrm),
             ("SKIN", root.skin), ("KDRV", k1), ("KDRV", k2), ("KDRV", k3), ("KDRV", k4)]
    plan = [(3, "S", ("intra", 1)), (3, (0, 2), ("pred", 0, 0)), (3, "S", ("pred", 1, 1)),
            (1, "S", None), (1, (3, 5), ("intra", 0)), (1, "S", None),
            (0, "S", None), (0, "S", ("intra", 1)),
            (2, "S", ("intra", 1)), (2, (8, 10), None), (2, "S", ("pred", 8, 0)),
            (4, "S", ("intra", 1)), (4, "S", None)]
    keys = {k: (root.B, root.V) for k in range(5)}
    F = len(plan)
    skim = derived.skim_payload(F, {0: (list(range(F)), list(range(F))),
                                    1: (list(range(F)), list(range(F))),
                                    2: ([0, 2, 3, 5, 6, 8, 10, 11, 12],
                                        [0, 1, 2, 5, 6, 8, 9, 10, 11]),
                                    3: ([2, 8, 11], [2, 9, 11])})

    def data_of(frames, skim=None):
        return assemble(single, order, frames, skim=skim, xfrm_split=(6,), resd_split=(7,))

    frames = _frames(rng, plan, keys, tmp, data_of)
    return data_of(frames, skim), [0, 1, 2, 4, 6, 8, 9, 11]


def interleaved(single, box, tmp):
    """KFRM and KDRV interleaved: keyframe 0 coded (single_mesh's: two submeshes, UVs, 128
    bones, SKIN 0), 1 derived from 0, 2 coded (no_uvs' box: no texture coordinates, 4 bones,
    SKIN 1), 3 derived from 2, 4 derived from 1 (depth 2 over the two-submesh base), 5 coded
    again (single_mesh's KFRM with another skin, 96 bones: SKIN 2); file order TEXR TEXR KFRM
    KDRV SKIN KFRM KDRV KDRV SKIN KFRM SKIN, so keyframe numbers count KFRM and KDRV chunks and
    SKIN j belongs to the j-th KFRM (keyframe 2's SKIN is SKIN 1, keyframe 5's SKIN 2). The
    box's frames come first (stored, interpolated, intra subdivided and predicted residuals),
    then each other keyframe's."""
    rng = np.random.default_rng(2002)
    a, b = Coded(single, tmp), Coded(box, tmp)
    ca, cb = Chain(a), Chain(b)
    ca.coded(0)
    cb.coded(2)
    k1 = ca.derive(rng, 1, 0, 5.3e-4, _seam_choose(rng, a, 30))
    k3 = cb.derive(rng, 3, 2, 9.1e-4, derived.random_walk(rng, 20), angle=0.3,
                   pivot_spread=0.08)
    k4 = ca.derive(rng, 4, 1, 2.7e-4, _seam_choose(rng, a, 50))
    order = [("TEXR", a.texr[0]), ("TEXR", a.texr[1]), ("KFRM", a.kfrm), ("KDRV", k1),
             ("SKIN", a.skin), ("KFRM", b.kfrm), ("KDRV", k3), ("KDRV", k4), ("SKIN", b.skin),
             ("KFRM", a.kfrm), ("SKIN", other_skin(rng, a, 96))]
    plan = [(3, "S", ("intra", 1)), (3, (0, 2), None), (3, "S", ("pred", 0, 0)),
            (2, "S", None), (1, "S", ("intra", 0)), (4, "S", ("intra", 1)), (0, "S", None),
            (5, "S", None)]
    keys = {0: (a.B, a.V), 1: (a.B, a.V), 4: (a.B, a.V), 2: (b.B, b.V), 3: (b.B, b.V),
            5: (96, a.V)}

    def data_of(frames):
        return assemble(single, order, frames)

    return data_of(_frames(rng, plan, keys, tmp, data_of)), [0, 1, 2, 3, 4, 5, 6, 7]


def other_skin(rng, coded, bones):
    """Another SKIN for a coded keyframe: `bones` pivots near its first ones, random ids and
    weights in four slots."""
    pivots = _pivots(rng, np.asarray(coded.pivots[:bones]), 0.02)
    ids = rng.integers(0, bones, size=(coded.V, 4))
    w = np.zeros((coded.V, 3), dtype=np.int64)
    for v in range(coded.V):
        cut = np.sort(rng.integers(0, (1 << 15) + 1, size=3))
        w[v] = [cut[1] - cut[0], cut[2] - cut[1], (1 << 15) - cut[2]]
    return crafted.skin(pivots, ids, w)


def faststart(single, tmp):
    """A faststart file (HEAD flag 0, INDX chunk 1) in the segment layout of
    t3dv-format-2.md 9: keyframe 0 coded (single_mesh's), 1 derived from 0 and 2 from 1, each
    KDRV placed after the XFRM chunk of the segment before the one that first needs it (frames
    0-1 use keyframe 0, 2-3 keyframe 1, 4-5 keyframe 2, the last with an intra residual)."""
    rng = np.random.default_rng(2003)
    root = Coded(single, tmp)
    ch = Chain(root)
    ch.coded(0)
    k1 = ch.derive(rng, 1, 0, 4.4e-4, _seam_choose(rng, root, 30))
    k2 = ch.derive(rng, 2, 1, 6.1e-4, _seam_choose(rng, root, 30))
    order = [("INDX", None), ("TEXR", root.texr[0]), ("TEXR", root.texr[1]),
             ("KFRM", root.kfrm), ("SKIN", root.skin), ("SEG", 0), ("KDRV", k1), ("SEG", 1),
             ("KDRV", k2), ("SEG", 2)]
    plan = [(0, "S", None), (0, "S", None), (1, "S", None), (1, "S", None), (2, "S", None),
            (2, "S", ("intra", 0))]
    keys = {k: (root.B, root.V) for k in range(3)}

    def data_of(frames):
        return assemble(single, order, frames, head_flags=1, xfrm_split=(2, 4),
                        resd_split=(2, 4))

    return data_of(_frames(rng, plan, keys, tmp, data_of)), [0, 2, 5]


def box_skin(rng, coded, bones=4):
    """A SKIN payload for a keyframe without one of its own: `bones` pivots in the keyframe's
    box, random ids, weights in three slots (some zero)."""
    lo, hi = coded.positions.min(axis=0), coded.positions.max(axis=0)
    pivots = rng.uniform(lo, hi, size=(bones, 3)).astype(np.float32)
    ids = rng.integers(0, bones, size=(coded.V, 4))
    w = np.zeros((coded.V, 3), dtype=np.int64)
    for v in range(coded.V):
        x = int(rng.integers(0, 1 << 15))
        y = int(rng.integers(0, (1 << 15) - x + 1))
        w[v] = [x, y, 0] if v % 3 else [0, 0, 0]
    return crafted.skin(pivots, ids, w)


def codes(fine_box, tmp):
    """Codes at the bound and the predictor's rounding, over a ribbon without UVs (ribbon_obj:
    842 vertices, t3dv encode; a 4-bone skin written here): keyframe 1 derived
    from 0 with step 1e-7 m whose x codes climb from the prediction by the largest difference
    (+32767) until they reach +2^24 exactly, whose y codes fall by the smallest (-32768) to
    -2^24 exactly, and whose z codes are random walks of the full difference range (sums and
    negative halves of every kind, floor((2 sum + n) / (2 n)) rounding upward); keyframe 2
    derived from 1 with step 1.0 m (the largest allowed) and differences -2 .. 2."""
    rng = np.random.default_rng(2004)
    probe = Coded(fine_box, tmp)
    root = Coded(fine_box, tmp, skin_payload=box_skin(rng, probe))
    ch = Chain(root)
    ch.coded(0)

    def bound(v, c, p, codes):
        if c == 0:
            return min(CODE_BOUND, p + 32767)
        if c == 1:
            return max(-CODE_BOUND, p - 32768)
        return p + int(rng.integers(-32768, 32768))

    k1 = ch.derive(rng, 1, 0, 1.0e-7, bound, angle=0.3, pivot_spread=0.1)
    reach = ch.codes[:, :2]
    assert (reach[:, 0] == CODE_BOUND).any() and (reach[:, 1] == -CODE_BOUND).any(), \
        "the codes do not reach the bound"
    k2 = ch.derive(rng, 2, 1, 1.0, derived.random_walk(rng, 2), angle=0.3, pivot_spread=0.1)
    order = [("KFRM", root.kfrm), ("SKIN", root.skin), ("KDRV", k1), ("KDRV", k2)]
    plan = [(1, "S", None), (2, "S", None), (1, "S", ("intra", 0))]
    keys = {k: (root.B, root.V) for k in range(3)}

    def data_of(frames):
        return assemble(fine_box, order, frames)

    return data_of(_frames(rng, plan, keys, tmp, data_of)), [0, 1, 2]


def depth64(box, tmp, links=64):
    """A chain of exactly max_derivation_depth (64) links over no_uvs' box (218 vertices, 4
    bones): keyframe j derived from j - 1 for j = 1 .. 64, each with small transforms, its own
    pivots and a random walk of codes; frame 0 uses keyframe 64 (the whole chain), frame 1
    keyframe 33. With links = 65 it is the must-reject vector of the limit."""
    rng = np.random.default_rng(2005)
    root = Coded(box, tmp)
    ch = Chain(root)
    ch.coded(0)
    order = [("KFRM", root.kfrm), ("SKIN", root.skin)]
    for j in range(1, links + 1):
        order.append(("KDRV", ch.derive(rng, j, j - 1, 5.0e-4, derived.random_walk(rng, 3),
                                        angle=0.04, pivot_spread=0.01)))
    plan = [(links, "S", None), (33, "S", None)]
    keys = {k: (root.B, root.V) for k in range(links + 1)}

    def data_of(frames):
        return assemble(box, order, frames)

    return data_of(_frames(rng, plan, keys, tmp, data_of)), [0, 1]


def small(box, tmp, minor=0, seed=2006):
    """The smallest 2.0 file: no_uvs' box (keyframe 0, coded) and keyframe 1 derived from it;
    frame 0 uses keyframe 1, frame 1 keyframe 0 (the base of the must-reject vectors)."""
    rng = np.random.default_rng(seed)
    root = Coded(box, tmp)
    ch = Chain(root)
    ch.coded(0)
    k1 = ch.derive(rng, 1, 0, 6.7e-4, derived.random_walk(rng, 30), angle=0.3,
                   pivot_spread=0.05)
    order = [("KFRM", root.kfrm), ("SKIN", root.skin), ("KDRV", k1)]
    plan = [(1, "S", None), (0, "S", None)]
    keys = {k: (root.B, root.V) for k in range(2)}

    def data_of(frames):
        return assemble(box, order, frames, minor=minor)

    return data_of(_frames(rng, plan, keys, tmp, data_of)), [0, 1]


def newer_minor(box, tmp, kdrv_reserved=True):
    """Version 2.1 (a newer minor of major 2, read by the newer-minor rules of 1.0, 2.0 section
    1): the small file with non-zero reserved bytes 1-3 in its frames' XFRM records and (with
    kdrv_reserved) in the KDRV's transform record, which a reader MUST ignore."""
    data, check = small(box, tmp, minor=1)
    m = Model(data)
    if kdrv_reserved:
        m.of_type(b"KDRV")[0].payload[17:20] = b"\x5a\xa5\x01"
    for i in range(len(m.frames)):
        m.patch_record(i, 0, 1, b"\x03\x00\x07")
    return m.write(), check


def ribbon_obj(path, quads=420, width=0.01, length=2.0):
    """An OBJ without texture coordinates: a flat ribbon of `quads` quads (2 (quads + 1)
    vertices), whose lower-neighbour chains (t3dv-format-2.md 4 step 3) run its whole length,
    so that codes can climb to the 2^24 bound (about 21845 per vertex with differences of
    32767)."""
    with open(path, "w") as f:
        f.write("# conformance hand-built ribbon without texture coordinates\n")
        for i in range(quads + 1):
            x = length * i / quads
            f.write("v %.7f 0.0000000 0.0000000\nv %.7f %.7f 0.0000000\n" % (x, x, width))
        for i in range(quads):
            a, b, c, d = 2 * i + 1, 2 * i + 2, 2 * i + 3, 2 * i + 4
            f.write(f"f {a} {c} {d}\nf {a} {d} {b}\n")
