"""Decoding one frame (spec/reconstruction.md section 5) with the checks of t3dv-format.md 7,
and the derived keyframes of the 2.0 draft (t3dv-format-2.md sections 4 and 5)."""

import numpy as np

import chunks
import recon
import subdivision
from container import MAX_DERIVATION_DEPTH
from errors import corrupt, limit

NONE = 0xFFFFFFFF


class Decoder:
    def __init__(self, f, tmpdir):
        self.f = f
        self.tmpdir = tmpdir
        self._keyframes = {}

    def keyframe(self, k):
        """Keyframe k: coded (a KFRM and its SKIN) or derived (a KDRV, 2.0 section 4), with
        positions (its rest), uvs, triangles, vertex_count and its binding: pivots, ids,
        weights."""
        if k not in self._keyframes:
            if self.f.coded[k] is None:
                return self._derived(k)
            kf = chunks.parse_keyframe(self.f, k, self.tmpdir)
            kf.pivots, kf.ids, kf.weights = chunks.parse_skin(self.f, k, kf.vertex_count)
            kf.depth = 0
            self._keyframes[k] = kf
        return self._keyframes[k]

    def _derived(self, k):
        """Derived keyframe k: its chain is followed by base links (each read from its KDRV's
        fixed prefix) down to a keyframe already decoded or coded, then decoded from there up."""
        f = self.f
        chain = [k]
        b = chunks.kdrv_base(f, k)
        while b not in self._keyframes and f.coded[b] is None:
            if len(chain) >= MAX_DERIVATION_DEPTH:
                raise limit(chunks._kdrv_where(f, k), f"derivation chain deeper than "
                            f"{MAX_DERIVATION_DEPTH} links")
            chain.append(b)
            b = chunks.kdrv_base(f, b)
        base = self.keyframe(b)
        if base.depth + len(chain) > MAX_DERIVATION_DEPTH:
            raise limit(chunks._kdrv_where(f, k), f"derivation chain of "
                        f"{base.depth + len(chain)} links, more than {MAX_DERIVATION_DEPTH}")
        for j in reversed(chain):
            base = self._keyframes[j] = self._derive(j, base)
        return base

    def _derive(self, k, base):
        """2.0 section 4: keyframe k from its decoded base."""
        V, B = base.vertex_count, len(base.pivots)
        d = chunks.parse_kdrv(self.f, k, V, B)
        _, q, t = self._dequantized(d.transforms)
        # steps 1-2: the base's rest skinned about the BASE's pivots with its bone ids, weights
        M = recon.bone_matrices(q, t, base.pivots)
        S = recon.skin(M, base.positions, base.ids, base.weights)
        # steps 3-4: lower neighbours over the base's triangles (the root's: computed once)
        if not hasattr(base, "lower"):
            base.lower = recon.lower_neighbours(base.triangles, V)
        codes, bad = recon.derived_codes(base.lower[0], base.lower[1], d.differences)
        if bad is not None:
            v, c, code = bad
            raise corrupt(d.where, f"vertex {v}, axis {'xyz'[c]}: displacement code {code} "
                          "outside [-2^24, 2^24]")
        kf = chunks.Keyframe()
        kf.positions = recon.derived_rest(S, codes, d.step)
        # step 5: the base's triangles, UVs and submeshes (the root's), its bone ids and
        # weights, the KDRV's pivots; weld classes are recomputed from kf.positions when used
        kf.uvs = base.uvs
        kf.triangles = base.triangles
        kf.vertex_count = V
        kf.pivots, kf.ids, kf.weights = d.pivots, base.ids, base.weights
        kf.lower = base.lower
        kf.depth = base.depth + 1
        kf.base = d.base
        return kf

    def _entry_keyframe(self, i):
        return int(self.f.frames[i]["keyframe"])

    def _stored(self, i, bones):
        rec = self.f.record(i, 0)
        x = chunks.parse_xfrm(self.f, i, rec, bones)
        if x[0] != "stored":
            return x
        return self._dequantized(x)

    def _dequantized(self, x):
        """A stored record's (q, t): rotations by reconstruction.md 1.1, translations by
        t3dv-format.md 7.3 (a frame's record, or a KDRV's transforms)."""
        _, codes, trans, step = x
        q = recon.dequantize(codes)
        t = (trans.astype(np.float32) * step).astype(np.float32)
        return ("stored", q, t)

    def transforms(self, i, kf):
        bones = len(kf.pivots)
        x = self._stored(i, bones)
        if x[0] == "stored":
            return x[1], x[2]
        _, a, b = x
        f = self.f
        w = f.where(f.record(i, 0)[1], b"XFRM") + f": frame {i}"
        if not (a < i < b < f.frame_count):
            raise corrupt(w, f"interpolation anchors {a}, {b} do not satisfy {a} < {i} < {b} "
                          f"< {f.frame_count}")
        k = self._entry_keyframe(i)
        if self._entry_keyframe(a) != k or self._entry_keyframe(b) != k:
            raise corrupt(w, "interpolation anchor with another keyframe")
        xa, xb = self._stored(a, bones), self._stored(b, bones)
        if xa[0] != "stored" or xb[0] != "stored":
            raise corrupt(w, "interpolation anchor whose record is not stored")
        return recon.interpolate(xa[1], xa[2], xb[1], xb[2], i, a, b)

    def residual(self, i, kf):
        """(r int64[V], step) or None: the chain of records from i down to its intra record,
        summed from the intra end; every r_j of the chain must lie in [-32767, 32767]."""
        f = self.f
        if f.record(i, 1) is None:
            return None
        k = self._entry_keyframe(i)
        intra = int(f.frames[i]["intra"])
        chain = []
        step = None
        own = None
        j = i
        while True:
            rec = f.record(j, 1)
            w = f.where(rec[1], b"RESD") + f": frame {j}"
            kind, h, base, values, sub = chunks.parse_resd(f, j, rec, kf.vertex_count,
                                                           3 * len(kf.triangles))
            if j == i:
                own = (w, sub)  # the frame's own midpoints (never predicted)
            if step is None:
                step = h
            elif np.float32(h).view(np.uint32) != np.float32(step).view(np.uint32):
                raise corrupt(w, "step differs from the predicted frame's")
            chain.append((w, values))
            if kind == 0:
                if j != intra:
                    raise corrupt(w, f"the chain of frame {i} ends at intra frame {j}, the "
                                  f"index names {intra}")
                break
            if base == NONE or base >= j:
                raise corrupt(w, f"base frame {base} does not precede frame {j}")
            if self._entry_keyframe(base) != k:
                raise corrupt(w, f"base frame {base} uses another keyframe")
            if f.record(base, 1) is None:
                raise corrupt(w, f"base frame {base} has no residual record")
            j = base
        r = None
        for w, values in reversed(chain):
            r = values if r is None else r + values
            if (np.abs(r) > 32767).any():
                raise corrupt(w, "decoded residual out of [-32767, 32767]")
        return r, step, own

    def frame(self, i):
        """(positions, UVs or None, triangles, weld classes of the output) of frame i; the
        output's normals are recon.normals over them (reconstruction.md section 5 item 5)."""
        f = self.f
        kf = self.keyframe(self._entry_keyframe(i))
        q, t = self.transforms(i, kf)
        M = recon.bone_matrices(q, t, kf.pivots)
        P = recon.skin(M, kf.positions, kf.ids, kf.weights)
        if not hasattr(kf, "weld"):
            kf.weld = recon.weld_classes(kf.positions)
        weld = kf.weld
        res = self.residual(i, kf)
        if res is not None:
            n = recon.normals(P, kf.triangles, weld)
            P = recon.displace(P, res[0], res[1], n)
            w, sub = res[2]
            if sub is not None:
                if not hasattr(kf, "subdivision"):
                    kf.subdivision = subdivision.topology(kf.triangles, weld)
                st = kf.subdivision
                if len(sub[1]) != len(st.weld_edges):
                    raise corrupt(w, f"{len(sub[1])} midpoints, the keyframe has "
                                  f"{len(st.weld_edges)} weld edges")
                P = subdivision.positions(st, P, n, sub[1], sub[0])
                uvs = None if kf.uvs is None else subdivision.uvs(st, kf.uvs)
                return P, uvs, st.triangles, subdivision.output_weld(st, weld)
        return P, kf.uvs, kf.triangles, weld
